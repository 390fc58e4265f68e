# sim_worker/episode: methods, prompt packs and the closed-loop episode runner.

# The project's default prompt pack (datasets/prompts/default/*.txt), compiled in.
set(UAVFARM_EMBEDDED_PROMPTS ${CMAKE_CURRENT_BINARY_DIR}/embedded_prompts.cc)
uavfarm_embed_files(OUT ${UAVFARM_EMBEDDED_PROMPTS} DIR ${PROJECT_SOURCE_DIR}/datasets/prompts/default
  PATTERNS *.txt HEADER sim_worker/episode/embedded_prompts.h
  NAMESPACE uavfarm::episode FUNCTION DefaultPackFiles TYPE EmbeddedPrompt
  COMMENT "Embedding the default prompt pack")

add_library(uavfarm_episode
  cpu_slots.cc
  methods.cc
  published_behaviour.cc)
uavfarm_target(uavfarm_episode)
target_sources(uavfarm_episode
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
    cpu_slots.h methods.h published_behaviour.h runner.h)
target_link_libraries(uavfarm_episode PUBLIC uavfarm_protos absl::status absl::statusor
  absl::strings absl::synchronization absl::time)

# The loop itself (prompt packs, gateway client, flights, policies, runner). Kept apart from
# uavfarm_episode so that the coordinator, which only needs the method rules, does not link the
# simulator and the interpreter.
if(TARGET uavfarm_script_aw)
  add_library(uavfarm_episode_loop
    closed_loop.cc
    episode_context.cc
    eval_accuracy.cc
    flight.cc
    llm_client.cc
    loop_policy.cc
    prompt_pack.cc
    published_run.cc
    verdict.cc
    ${UAVFARM_EMBEDDED_PROMPTS})
  uavfarm_target(uavfarm_episode_loop)
  target_sources(uavfarm_episode_loop
    PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
      closed_loop.h eval_accuracy.h flight.h llm_client.h loop_policy.h prompt_pack.h verdict.h
    PRIVATE FILE_SET internal_headers TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES
      embedded_prompts.h published_run.h)
  target_link_libraries(uavfarm_episode_loop PUBLIC
    uavfarm_episode uavfarm_observe uavfarm_scoring uavfarm_script_aw uavfarm_script_proto
    uavfarm_skills uavfarm_oracle uavfarm_datasets uavfarm_protos gRPC::grpc++ absl::status
    absl::statusor absl::strings absl::str_format absl::synchronization absl::time
    PRIVATE uavfarm_base_rpc nlohmann_json::nlohmann_json uavfarm_base_log)
endif()
