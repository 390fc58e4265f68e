# The sandboxed interpreter for LLM-written drone scripts (no dependency on the simulator).
add_library(uavfarm_script
  errors.cc
  lexer.cc
  parser.cc
  parser_statements.cc
  parser_expressions.cc
  parser_strings.cc
  value.cc
  format.cc
  interpreter.cc
  statements.cc
  expressions.cc
  comprehensions.cc
  calls.cc
  access.cc
  operators.cc
  comparisons.cc
  formatting.cc
  objects.cc
  builtins.cc
  builtins_iteration.cc
  builtins_numeric.cc
  builtins_types.cc
  builtin_classes.cc
  math_module.cc
  methods.cc
  skill_host.cc
  extract.cc
  session.cc)
uavfarm_target(uavfarm_script)
target_sources(uavfarm_script
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    ast.h errors.h extract.h interpreter.h limits.h parser.h session.h skill_host.h value.h
  PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    builtins_internal.h format.h interpreter_internal.h lexer.h parser_internal.h runtime.h)
target_link_libraries(uavfarm_script PUBLIC uavfarm_base
  absl::status absl::statusor absl::strings absl::str_format absl::flat_hash_map
  absl::flat_hash_set absl::hash)

# ScriptLimits (wire API) → Limits; separate so the core builds without the protobuf code.
add_library(uavfarm_script_proto limits_proto.cc)
uavfarm_target(uavfarm_script_proto)
target_sources(uavfarm_script_proto
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    limits_proto.h)
target_link_libraries(uavfarm_script_proto PUBLIC uavfarm_script uavfarm_protos)

# Adapter from the simulator's skill API to the interpreter's SkillHost, built once the skills
# library exists.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/aw_binding.cc AND TARGET uavfarm_skills)
  add_library(uavfarm_script_aw aw_binding.cc)
  uavfarm_target(uavfarm_script_aw)
  target_sources(uavfarm_script_aw
    PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
      aw_binding.h)
  target_link_libraries(uavfarm_script_aw PUBLIC uavfarm_script uavfarm_skills)
endif()
