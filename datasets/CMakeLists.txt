# datasets: task-suite loaders (published CLGSCE layout, native textproto).
add_library(uavfarm_datasets
  clgsce.cc
  suite_io.cc)
uavfarm_target(uavfarm_datasets)
target_sources(uavfarm_datasets
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    clgsce.h suite_io.h)
target_link_libraries(uavfarm_datasets PUBLIC uavfarm_protos uavfarm_base_proto uavfarm_base absl::status absl::statusor
  absl::strings absl::str_format)

# The procedural task generator and the shipped-suite tool.
add_subdirectory(generator)
