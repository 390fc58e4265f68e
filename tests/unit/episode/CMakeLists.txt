# Tests of the closed loop (sim_worker/episode) and the observation renderers.
if(TARGET uavfarm_episode_loop)
  uavfarm_test(episode_test
    SOURCES render_test.cc verdict_prompt_test.cc closed_loop_test.cc eval_accuracy_test.cc
            golden_test.cc synthetic_test.cc corpus_flight_test.cc llm_client_test.cc
            hostile_reply_test.cc published_prompts_test.cc scripted_gateway.cc
    LIBS uavfarm_episode_loop uavfarm_gateway uavfarm_synthetic uavfarm_datasets uavfarm_base_proto
         gRPC::grpc++ nlohmann_json::nlohmann_json)
endif()

# The published-exact mode against the authors' evaluate.py, run by python3 (skipped without it).
find_program(UAVFARM_PYTHON3 NAMES python3)
if(TARGET uavfarm_episode_loop AND TARGET uavfarm_synthetic AND UAVFARM_PYTHON3)
  uavfarm_test(published_exact_test
    SOURCES published_exact_test.cc published_episode_test.cc scripted_gateway.cc
    LIBS uavfarm_episode_loop uavfarm_synthetic uavfarm_datasets uavfarm_gateway
         uavfarm_base_proto gRPC::grpc++ nlohmann_json::nlohmann_json)
  target_compile_definitions(published_exact_test PRIVATE UAVFARM_PYTHON3="${UAVFARM_PYTHON3}")
endif()
