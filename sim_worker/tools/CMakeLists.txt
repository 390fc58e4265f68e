# Tools over the simulator that are not services.

# Regenerates (or checks) the shipped suites and flies every task's ground truth in the
# simulator (the oracle); run through scripts/generate-suites.
add_executable(uavfarm-generate-suites generate_suites_main.cc)
uavfarm_target(uavfarm-generate-suites)
target_link_libraries(uavfarm-generate-suites PRIVATE uavfarm_base_log uavfarm_datasets uavfarm_generator uavfarm_oracle
  uavfarm_scoring absl::flags absl::flags_parse absl::strings absl::str_format)
