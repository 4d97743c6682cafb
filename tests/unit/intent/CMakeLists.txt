aura_add_test(test_intent
  SOURCES test_answer.cpp test_prompt.cpp
  LIBRARIES aura_intent_core aura_task)

# The plugin over a real socket, against the model area's local OpenAI-compatible server.
if(TARGET aura_model AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../model/fake_openai_server.cpp)
  find_package(OpenSSL REQUIRED)
  aura_add_test(test_intent_plugin
    SOURCES test_intent_plugin.cpp ../model/fake_openai_server.cpp
    LIBRARIES aura_plugin aura_model aura_task Boost::headers OpenSSL::SSL OpenSSL::Crypto Threads::Threads
              spdlog::spdlog aura_opencv)
  if(TARGET test_intent_plugin)
    add_dependencies(test_intent_plugin aura_plugin_intent)
  endif()
endif()
