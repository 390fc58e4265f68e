# Control: reference trajectories and the cascaded flight controller with motor mixing.
add_library(uavfarm_control
  flight_controller.cc
  trajectory.cc)
uavfarm_target(uavfarm_control)
target_sources(uavfarm_control
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    flight_controller.h trajectory.h)
target_link_libraries(uavfarm_control
  PUBLIC uavfarm_physics Eigen3::Eigen absl::status absl::statusor absl::str_format
  PRIVATE uavfarm_base)
