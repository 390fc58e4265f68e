# The fake OpenAI-compatible server, shared by the gateway tests and benchmarks.
add_library(uavfarm_gateway_fake_openai STATIC fake_openai_server.cc)
uavfarm_target(uavfarm_gateway_fake_openai)
target_link_libraries(uavfarm_gateway_fake_openai
  PUBLIC absl::synchronization absl::time
  PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json absl::strings)

find_package(OpenSSL REQUIRED)
uavfarm_test(gateway_test
  SOURCES retry_test.cc limiter_test.cc cache_test.cc config_test.cc gateway_http_test.cc budget_test.cc
          hostile_reply_test.cc test_certs.cc
  LIBS uavfarm_gateway uavfarm_gateway_fake_openai CURL::libcurl OpenSSL::Crypto
       nlohmann_json::nlohmann_json gRPC::grpc++ SQLite::SQLite3)

uavfarm_test(gateway_stream_test
  SOURCES stream_test.cc
  LIBS uavfarm_gateway uavfarm_gateway_fake_openai CURL::libcurl nlohmann_json::nlohmann_json)

# The HTTP front as a faithful OpenAI-compatible proxy (forwarded fields, kept replies, errors,
# request ids, n, models/{id}, cache control).
uavfarm_test(gateway_fidelity_test
  SOURCES gateway_fidelity_test.cc
  LIBS uavfarm_gateway uavfarm_synthetic uavfarm_gateway_fake_openai CURL::libcurl nlohmann_json::nlohmann_json
       SQLite::SQLite3)

# Overload behaviour of the gateway and its HTTP front, against a raw-socket upstream.
uavfarm_test(gateway_overload_test
  SOURCES overload_test.cc elastic_task_queue_test.cc
  LIBS uavfarm_gateway PkgConfig::HTTPLIB nlohmann_json::nlohmann_json gRPC::grpc++)
