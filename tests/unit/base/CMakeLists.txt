uavfarm_test(base_test
  SOURCES utf8_test.cc file_test.cc textproto_test.cc csv_test.cc secret_test.cc
  LIBS uavfarm_base_proto uavfarm_protos)

uavfarm_test(base_log_test
  SOURCES log_test.cc
  LIBS uavfarm_base_log nlohmann_json::nlohmann_json)

# base/rpc: the status conversion between absl and gRPC (links gRPC, so a binary of its own).
uavfarm_test(base_rpc_test
  SOURCES rpc_status_test.cc
  LIBS uavfarm_base_rpc)

# The pure part of base: hashing, seeded random, angles.
uavfarm_test(base_hash_random_angles_test
  SOURCES hash_test.cc random_test.cc angles_test.cc
  LIBS uavfarm_base)
