# The oracle validator: flies ground truth through the skills, segments the trace (observe) and
# scores it (scoring), so it sits above all three.
add_library(uavfarm_oracle
  oracle.cc)
uavfarm_target(uavfarm_oracle)
target_sources(uavfarm_oracle
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    oracle.h)
target_link_libraries(uavfarm_oracle
  PUBLIC uavfarm_skills uavfarm_observe uavfarm_scoring uavfarm_protos absl::status
         absl::statusor absl::str_format
  PRIVATE uavfarm_base)
