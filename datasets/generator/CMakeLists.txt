# The procedural task generator (pure: datasets and protos only, no simulator).
add_library(uavfarm_generator
  basic_families.cc
  complexity.cc
  generator.cc
  pattern_families.cc
  plan.cc
  text.cc)
uavfarm_target(uavfarm_generator)
target_sources(uavfarm_generator
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    families.h generator.h rng.h
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    complexity.h plan.h text.h)
target_link_libraries(uavfarm_generator PUBLIC uavfarm_base uavfarm_protos absl::status
  absl::statusor absl::strings absl::str_format)
