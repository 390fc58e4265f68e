# Deploy integration tests: real binaries, real sockets.
#   deploy_auth_tls_test   token and TLS refusals, health probes, graceful coordinator stop (loopback)
#   deploy_multihost_test  gateway+coordinator and two workers in three network namespaces; one
#                          worker's link is cut mid-sweep (needs root; skipped otherwise)
add_executable(deploy_farm_client farm_client.cc)
uavfarm_target(deploy_farm_client)
target_link_libraries(deploy_farm_client PRIVATE uavfarm_coordinator uavfarm_base_rpc absl::flags
  absl::flags_parse absl::str_format)

set(UAVFARM_DEPLOY_TEST_BINARIES uavfarm-coordinator uavfarm-worker uavfarm-gateway
    uavfarm-health-probe deploy_farm_client)
foreach(test auth_tls multihost)
  add_test(NAME deploy_${test}_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${test}_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
            ${CMAKE_CURRENT_SOURCE_DIR} ${UAVFARM_CLGSCE_DIR})
  set_tests_properties(deploy_${test}_test PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)
endforeach()
# The network namespaces and addresses are the multi-host test's own; never run two at once.
set_tests_properties(deploy_multihost_test PROPERTIES RUN_SERIAL TRUE)
