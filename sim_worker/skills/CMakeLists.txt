# Skills: the `aw` API over one simulated vehicle (parity with the paper's AirSim wrapper).
add_library(uavfarm_skills
  skill_value.cc
  skills.cc)
uavfarm_target(uavfarm_skills)
target_sources(uavfarm_skills
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    skill_value.h skills.h)
target_link_libraries(uavfarm_skills
  PUBLIC uavfarm_physics uavfarm_control uavfarm_protos absl::status absl::statusor
         absl::strings absl::str_format absl::function_ref)
