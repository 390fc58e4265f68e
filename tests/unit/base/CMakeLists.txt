uavfarm_test(base_test
  SOURCES utf8_test.cc file_test.cc
  LIBS uavfarm_base_proto uavfarm_protos)
