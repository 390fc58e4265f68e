# llm_gateway: the only component that talks to LLM providers (see docs/gateway.md).
find_package(OpenSSL REQUIRED)

# What a provider is and the registry the gateway creates providers from (by the profile's
# provider name). Providers of their own library (synthetic) link this, not the gateway.
add_library(uavfarm_gateway_provider providers/provider.cc)
uavfarm_target(uavfarm_gateway_provider)
target_sources(uavfarm_gateway_provider
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    clock.h providers/provider.h)
target_link_libraries(uavfarm_gateway_provider PUBLIC uavfarm_protos nlohmann_json::nlohmann_json
  absl::status absl::statusor absl::strings absl::synchronization absl::time)

add_library(uavfarm_gateway
  accounting.cc
  auth.cc
  cache.cc
  cache_key.cc
  client_connection.cc
  config.cc
  default_providers.cc
  elastic_task_queue.cc
  gateway.cc
  http_front.cc
  http_stream.cc
  limiter.cc
  log.cc
  provider_error.cc
  request_fields.cc
  retry.cc
  server.cc
  providers/openai.cc
  providers/replay.cc
  providers/sse.cc)
uavfarm_target(uavfarm_gateway)
target_sources(uavfarm_gateway
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    accounting.h cache.h config.h default_providers.h gateway.h http_front.h limiter.h log.h
    retry.h server.h
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    auth.h cache_key.h client_connection.h elastic_task_queue.h http_stream.h provider_error.h
    providers/openai.h providers/replay.h providers/sse.h request_fields.h)
target_link_libraries(uavfarm_gateway
  PUBLIC uavfarm_gateway_provider uavfarm_protos uavfarm_base_proto uavfarm_base_log absl::status absl::statusor absl::strings absl::str_format
         absl::synchronization absl::time
  PRIVATE CURL::libcurl SQLite::SQLite3 OpenSSL::Crypto PkgConfig::HTTPLIB
          nlohmann_json::nlohmann_json gRPC::grpc++ gRPC::grpc++_reflection absl::cleanup Threads::Threads
          uavfarm_base_rpc)
add_subdirectory(providers/synthetic)

add_executable(uavfarm-gateway main.cc)
uavfarm_target(uavfarm-gateway)
target_link_libraries(uavfarm-gateway PRIVATE uavfarm_gateway uavfarm_synthetic uavfarm_version absl::flags absl::flags_parse
                      absl::flags_usage)
