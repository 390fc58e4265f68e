# Physics: the Bullet world, the quadrotor rigid body with rotors and drag, vehicle profiles and
# sensor noise.
add_library(uavfarm_physics
  vehicle_profile.cc
  noise.cc
  world.cc)
uavfarm_target(uavfarm_physics)
target_sources(uavfarm_physics
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    noise.h vehicle_profile.h world.h)
target_link_libraries(uavfarm_physics
  PUBLIC uavfarm_protos uavfarm_bullet Eigen3::Eigen absl::status absl::statusor absl::strings
         absl::str_format
  PRIVATE uavfarm_base)
