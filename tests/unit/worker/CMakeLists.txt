# Tests of the worker's flow control: CPU slots and the in-flight window (the pull loop itself is
# tested against a real coordinator in tests/unit/coordinator/farm_test.cc).
uavfarm_test(worker_test
  SOURCES cpu_slots_test.cc in_flight_window_test.cc report_utf8_test.cc
  LIBS uavfarm_worker uavfarm_episode)

# SimWorker.Execute over real gRPC (the service needs the whole closed loop, like the binary).
if(TARGET uavfarm_execute)
  uavfarm_test(worker_execute_test
    SOURCES execute_service_test.cc
    LIBS uavfarm_execute gRPC::grpc++)
endif()
