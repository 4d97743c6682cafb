aura_add_test(test_intent
  SOURCES test_answer.cpp test_prompt.cpp
  LIBRARIES aura_intent_core aura_task)

# The plugin over a real socket, against the model area's local OpenAI-compatible server.
if(TARGET aura_test_openai_server)
  aura_add_test(test_intent_plugin
    SOURCES test_intent_plugin.cpp test_intent_no_leak.cpp
    LIBRARIES aura_plugin aura_task aura_test_openai_server)
  if(TARGET test_intent_plugin)
    add_dependencies(test_intent_plugin aura_plugin_intent)
  endif()
endif()
