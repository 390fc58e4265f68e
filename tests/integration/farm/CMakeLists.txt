# Fault tests: the farm's binaries as real processes on 127.0.0.1, killed with real signals.
if(TARGET uavfarm-worker AND TARGET uavfarm-gateway)
  uavfarm_test(farm_fault_test
    SOURCES fault_test.cc
    LIBS uavfarm_coordinator uavfarm_embedded)
  add_dependencies(farm_fault_test uavfarm uavfarm-worker uavfarm-coordinator uavfarm-gateway)
endif()

if(TARGET uavfarm_embedded)
  uavfarm_test(embedded_test
    SOURCES embedded_test.cc
    LIBS uavfarm_embedded)
  # specs/paper-published.textproto as shipped, on the synthetic LLM.
  uavfarm_test(published_spec_test
    SOURCES published_spec_test.cc
    LIBS uavfarm_embedded)
endif()

# Hostile text (a script printing a lone surrogate, a task file that is not UTF-8) through the
# embedded farm, with replies from the in-process OpenAI-compatible fake.
if(TARGET uavfarm_embedded)
  uavfarm_test(hostile_text_test
    SOURCES hostile_text_test.cc
    LIBS uavfarm_embedded uavfarm_gateway_fake_openai)
endif()

if(TARGET uavfarm-worker AND TARGET uavfarm-gateway)
  add_test(NAME local_farm_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/local_farm_test.sh ${PROJECT_SOURCE_DIR}
            ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${UAVFARM_CLGSCE_DIR})
  set_tests_properties(local_farm_test PROPERTIES TIMEOUT 300)
endif()

# fake-openai: an OpenAI-compatible server on 127.0.0.1 for integration tests and benchmarks.
add_executable(fake-openai fake_openai_main.cc)
uavfarm_target(fake-openai)
target_link_libraries(fake-openai PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  absl::flags absl::flags_parse absl::flags_usage absl::strings absl::str_format
  absl::synchronization absl::time Threads::Threads)

# The README's "Against a real model" steps, run literally against fake-openai.
if(TARGET uavfarm)
  uavfarm_test(readme_real_model_test
    SOURCES readme_real_model_test.cc
    LIBS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json absl::strings)
  add_dependencies(readme_real_model_test uavfarm fake-openai)
endif()

# `uavfarm run|submit --dry_run` as a real process.
if(TARGET uavfarm)
  uavfarm_test(dry_run_cli_test
    SOURCES dry_run_cli_test.cc
    LIBS absl::strings)
  add_dependencies(dry_run_cli_test uavfarm)
endif()

# `uavfarm run` as a real process: refused specs, signals, storage errors.
if(TARGET uavfarm)
  uavfarm_test(run_cli_test
    SOURCES run_cli_test.cc
    LIBS absl::strings SQLite::SQLite3)
  add_dependencies(run_cli_test uavfarm uavfarm-coordinator)
endif()

# `uavfarm` as a real process: per-command --help, flags and exit codes.
if(TARGET uavfarm)
  uavfarm_test(cli_usage_test
    SOURCES cli_usage_test.cc
    LIBS absl::strings)
  add_dependencies(cli_usage_test uavfarm)
endif()

# The log on stderr of `uavfarm` as a real process: JSON lines, per-episode events, no flood.
if(TARGET uavfarm)
  uavfarm_test(log_cli_test
    SOURCES log_cli_test.cc
    LIBS absl::strings nlohmann_json::nlohmann_json)
  add_dependencies(log_cli_test uavfarm)
endif()
