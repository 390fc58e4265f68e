# scoring: action matching, completeness/SR, statistics, result tables and their renderers.
# A pure library: depends only on base, the v1 protos, Abseil and nlohmann_json.
add_library(uavfarm_scoring
  match.cc
  metrics.cc
  power.cc
  render.cc
  report_tables.cc
  stats.cc
  svg.cc
  table.cc)
uavfarm_target(uavfarm_scoring)
target_sources(uavfarm_scoring
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    match.h metrics.h power.h render.h report_tables.h stats.h svg.h table.h)
target_link_libraries(uavfarm_scoring
  PUBLIC uavfarm_base uavfarm_protos absl::status absl::statusor absl::strings absl::str_format
         absl::span
  PRIVATE nlohmann_json::nlohmann_json)
