# coordinator: planner, scheduler, journal, aggregation, and the `uavfarm` CLI.
find_package(OpenSSL REQUIRED)
add_library(uavfarm_coordinator
  episode_actions.cc
  episode_key.cc
  episode_list.cc
  episode_plot.cc
  export.cc
  finisher.cc
  ids.cc
  journal.cc
  planner.cc
  preflight.cc
  report.cc
  report_caps.cc
  report_cells.cc
  report_eval_accuracy.cc
  report_failures.cc
  report_figures.cc
  report_files.cc
  report_labels.cc
  report_methods.cc
  report_page.cc
  report_paired.cc
  report_prompts.cc
  report_replies.cc
  run_dir.cc
  server.cc
  service.cc
  spec.cc
  svg_png.cc)
uavfarm_target(uavfarm_coordinator)
target_sources(uavfarm_coordinator
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    episode_actions.h episode_key.h episode_list.h episode_plot.h export.h finisher.h journal.h
    planner.h preflight.h report.h report_page.h run_dir.h server.h service.h spec.h svg_png.h
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    ids.h report_caps.h report_cells.h report_eval_accuracy.h report_failures.h report_figures.h
    report_labels.h report_methods.h report_paired.h report_prompts.h report_replies.h)
target_link_libraries(uavfarm_coordinator PUBLIC
  uavfarm_protos uavfarm_base_proto uavfarm_datasets uavfarm_scoring uavfarm_episode uavfarm_base_rpc
  uavfarm_base_log
  gRPC::grpc++ SQLite::SQLite3 OpenSSL::Crypto nlohmann_json::nlohmann_json absl::flat_hash_set absl::status absl::statusor absl::strings absl::synchronization absl::time)
target_link_libraries(uavfarm_coordinator PRIVATE PkgConfig::RSVG)

# The episode viewer (`uavfarm view`): its web files are compiled in, so it works offline.
set(UAVFARM_VIEWER_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)
uavfarm_embed_files(OUT ${UAVFARM_VIEWER_ASSETS} DIR ${CMAKE_CURRENT_SOURCE_DIR}/viewer/www
  PATTERNS *.html *.js *.css HEADER coordinator/viewer/viewer_assets.h
  NAMESPACE uavfarm::coordinator FUNCTION ViewerAssets TYPE ViewerAsset
  COMMENT "Embedding the episode viewer's web files")
add_library(uavfarm_viewer viewer/viewer.cc viewer/viewer_data.cc ${UAVFARM_VIEWER_ASSETS})
uavfarm_target(uavfarm_viewer)
target_sources(uavfarm_viewer
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    viewer/viewer.h
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    viewer/viewer_assets.h viewer/viewer_data.h)
target_link_libraries(uavfarm_viewer PUBLIC uavfarm_coordinator
  PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

add_library(uavfarm_embedded embedded.cc dry_run.cc progress.cc synthetic_plan.cc)
uavfarm_target(uavfarm_embedded)
target_sources(uavfarm_embedded
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    dry_run.h embedded.h progress.h synthetic_plan.h)
target_link_libraries(uavfarm_embedded PUBLIC uavfarm_coordinator uavfarm_gateway uavfarm_synthetic uavfarm_worker
  uavfarm_episode_loop)

add_executable(uavfarm
  cli/episodes_command.cc
  cli/eval_accuracy_command.cc
  cli/export_command.cc
  cli/fly_command.cc
  cli/farm_commands.cc
  cli/run_command.cc
  cli/main.cc
  cli/plan_command.cc
  cli/plot_command.cc
  cli/run_lookup.cc
  cli/show_command.cc
  cli/suites_command.cc
  cli/view_command.cc
  cli/validate_suite_command.cc)
uavfarm_target(uavfarm)
target_sources(uavfarm
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    cli/commands.h cli/run_lookup.h)
target_link_libraries(uavfarm PRIVATE
  uavfarm_coordinator uavfarm_embedded uavfarm_viewer uavfarm_datasets uavfarm_generator uavfarm_oracle
  absl::flags absl::flags_parse absl::flags_usage absl::strings absl::str_format)

target_link_libraries(uavfarm PRIVATE uavfarm_episode_loop uavfarm_gateway uavfarm_synthetic uavfarm_version)

# Prometheus metrics of the coordinator (GET /metrics on --metrics_listen).
add_library(uavfarm_coordinator_metrics metrics.cc)
uavfarm_target(uavfarm_coordinator_metrics)
target_sources(uavfarm_coordinator_metrics
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    metrics.h)
target_link_libraries(uavfarm_coordinator_metrics PUBLIC uavfarm_coordinator
  PRIVATE PkgConfig::HTTPLIB)

add_executable(uavfarm-coordinator main.cc)
uavfarm_target(uavfarm-coordinator)
target_link_libraries(uavfarm-coordinator PRIVATE uavfarm_coordinator uavfarm_coordinator_metrics
  uavfarm_version absl::flags absl::flags_parse absl::flags_usage)
