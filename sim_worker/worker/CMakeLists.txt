# sim_worker/worker: the pull loop that leases episodes from the coordinator and reports them.

add_library(uavfarm_worker in_flight_window.cc pull_loop.cc)
uavfarm_target(uavfarm_worker)
target_sources(uavfarm_worker
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    in_flight_window.h pull_loop.h)
target_link_libraries(uavfarm_worker PUBLIC uavfarm_protos uavfarm_base_proto uavfarm_episode gRPC::grpc++
  absl::synchronization absl::time PRIVATE uavfarm_base_log)

# The SimWorker.Execute service and the worker binary need the whole closed loop.
if(TARGET uavfarm_episode_loop)
  add_library(uavfarm_execute execute_service.cc)
  uavfarm_target(uavfarm_execute)
  target_sources(uavfarm_execute
    PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
      execute_service.h)
  target_link_libraries(uavfarm_execute PUBLIC uavfarm_protos uavfarm_episode_loop
    uavfarm_observe uavfarm_scoring uavfarm_base_rpc gRPC::grpc++)

  add_executable(uavfarm-worker main.cc)
  uavfarm_target(uavfarm-worker)
  target_link_libraries(uavfarm-worker PRIVATE uavfarm_base_log uavfarm_worker uavfarm_execute uavfarm_base_rpc uavfarm_version
    uavfarm_episode_loop absl::flags absl::flags_parse absl::flags_usage)
endif()
