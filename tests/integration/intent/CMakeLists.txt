# The intent monitor through aura-host on a generated hand_layup episode, against the local
# OpenAI-compatible server of tests/unit/model: record the answers into the model cache,
# then replay the run with the server gone.
if(NOT TARGET aura-host OR NOT TARGET aura_test_openai_server)
  return()
endif()
aura_add_test(test_intent_host
  SOURCES test_intent_host.cpp
  LIBRARIES aura_task aura_test_openai_server)
if(TARGET test_intent_host)
  add_dependencies(test_intent_host aura-host aura-eval aura_plugin_intent aura_plugin_perception aura_plugin_hybrid_bt
                   aura_plugin_prog)
  target_compile_definitions(test_intent_host PRIVATE
    AURA_HOST_EXE="$<TARGET_FILE:aura-host>" AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
endif()
