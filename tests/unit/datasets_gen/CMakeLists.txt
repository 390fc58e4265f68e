# The procedural task generator: plans, complexity rule on the published tasks, families'
# properties, descriptions against ground truth, shipped suites (byte-identical regeneration)
# and oracle flights.
uavfarm_test(datasets_gen_test
  SOURCES plan_test.cc complexity_test.cc families_test.cc text_agreement_test.cc
          shipped_suites_test.cc
  LIBS uavfarm_datasets uavfarm_generator uavfarm_oracle uavfarm_scoring)
