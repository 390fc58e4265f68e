# The synthetic LLM provider: a seeded error model of a code generator and an evaluator
# (docs/synthetic-llm.md). The gateway registers it as provider "synthetic".
#
# The defaults file is compiled in, so it stays the one place the defaults live.
set(UAVFARM_SYNTHETIC_DEFAULTS ${PROJECT_SOURCE_DIR}/llm_gateway/config/synthetic.textproto)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${UAVFARM_SYNTHETIC_DEFAULTS})
file(READ ${UAVFARM_SYNTHETIC_DEFAULTS} UAVFARM_SYNTHETIC_DEFAULTS_TEXT)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/synthetic_defaults.cc.tmp
  "// Generated from llm_gateway/config/synthetic.textproto; do not edit.\n"
  "namespace uavfarm::synthetic {\n"
  "extern const char kSyntheticDefaultsText[];\n"
  "const char kSyntheticDefaultsText[] = R\"uavfarm_defaults(${UAVFARM_SYNTHETIC_DEFAULTS_TEXT})uavfarm_defaults\";\n"
  "}  // namespace uavfarm::synthetic\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/synthetic_defaults.cc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/synthetic_defaults.cc COPYONLY)

add_library(uavfarm_synthetic
  code_writer.cc
  flight_plan.cc
  observation_parser.cc
  seeded_random.cc
  synthetic_config.cc
  synthetic_evaluator.cc
  synthetic_generator.cc
  synthetic_provider.cc
  ${CMAKE_CURRENT_BINARY_DIR}/synthetic_defaults.cc)
uavfarm_target(uavfarm_synthetic)
target_sources(uavfarm_synthetic
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    synthetic_provider.h
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    code_writer.h flight_plan.h observation_parser.h seeded_random.h synthetic_config.h
    synthetic_evaluator.h synthetic_generator.h)
# Implements the provider interface (uavfarm_gateway_provider); the program that assembles a
# gateway registers it (RegisterSyntheticProvider), so the gateway library does not link it.
target_link_libraries(uavfarm_synthetic
  PUBLIC uavfarm_gateway_provider uavfarm_base uavfarm_base_proto uavfarm_protos uavfarm_datasets absl::status absl::statusor absl::strings
         absl::str_format absl::synchronization absl::time)
