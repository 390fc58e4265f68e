# Observation: action segmentation of traces and the observation renderers.
add_library(uavfarm_observe
  render.cc
  segmentation.cc)
uavfarm_target(uavfarm_observe)
target_sources(uavfarm_observe
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    render.h segmentation.h)
target_link_libraries(uavfarm_observe PUBLIC uavfarm_scoring uavfarm_protos absl::status
  absl::strings absl::str_format absl::synchronization PRIVATE uavfarm_base)
