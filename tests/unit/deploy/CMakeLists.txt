# Deploy: transport security, health and reflection of the farm's servers (C++), the
# coordinator's metrics endpoint (C++), and the shipped Dockerfile, compose file and Kubernetes
# manifests (Python with PyYAML and jsonschema, kustomize if present).
uavfarm_test(deploy_test
  SOURCES rpc_security_test.cc
  LIBS uavfarm_coordinator uavfarm_base_rpc absl::flags)

find_program(UAVFARM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(UAVFARM_PYTHON3 NAMES python3)
add_test(NAME deploy_files_test
  COMMAND ${UAVFARM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy_files.py
          ${PROJECT_SOURCE_DIR}/deploy)
# The same checks without kubectl: base + overlays merged by the script itself (what runs on a
# machine without kubectl; Debian 12's kubernetes-client is too old for these kustomizations).
add_test(NAME deploy_files_no_kustomize_test
  COMMAND ${CMAKE_COMMAND} -E env KUBECTL=
          ${UAVFARM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy_files.py
          ${PROJECT_SOURCE_DIR}/deploy)
# The schemas of schemas/kubernetes.json: the shipped overlays conform, and manifests with a
# field of the wrong type, a misspelt field or an unknown kind are refused.
add_test(NAME deploy_schema_test
  COMMAND ${UAVFARM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/k8s_schema_test.py
          ${PROJECT_SOURCE_DIR}/deploy)
set_tests_properties(deploy_files_test deploy_files_no_kustomize_test deploy_schema_test
  PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

# The coordinator's Prometheus endpoint (real HTTP, real coordinator and binary on loopback).
uavfarm_test(deploy_metrics_test
  SOURCES metrics_test.cc
  LIBS uavfarm_coordinator_metrics uavfarm_coordinator PkgConfig::HTTPLIB)
add_dependencies(deploy_metrics_test uavfarm-coordinator)
