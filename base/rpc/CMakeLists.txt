# base/rpc: how every farm service serves and calls gRPC — TLS, bearer token, health checking,
# reflection, environment fallbacks for flags, and absl::Status <-> grpc::Status. The only part
# of base that links gRPC, so the pure base targets stay light.
add_library(uavfarm_base_rpc env_flags.cc rpc_security.cc rpc_server.cc status.cc)
uavfarm_target(uavfarm_base_rpc)
target_sources(uavfarm_base_rpc
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    env_flags.h rpc_security.h rpc_server.h status.h)
target_link_libraries(uavfarm_base_rpc PUBLIC uavfarm_base uavfarm_base_log gRPC::grpc++ gRPC::grpc++_reflection absl::status
  absl::statusor absl::strings absl::time absl::flags absl::flags_reflection)

# One gRPC health check of any farm service, for Docker HEALTHCHECK and exec probes.
add_executable(uavfarm-health-probe health_probe_main.cc)
uavfarm_target(uavfarm-health-probe)
target_link_libraries(uavfarm-health-probe PRIVATE uavfarm_base_rpc absl::flags absl::flags_parse
  absl::flags_usage)
