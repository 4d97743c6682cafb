# The intent monitor (paper §3.3.1). aura_intent_core holds the answer schema and
# validator, the prompt templates and the config, so tests and the fuzzer link them
# directly; the plugin wraps them behind the C ABI. The task model it shares with the
# replay monitor is in plugins/support.
add_library(aura_intent_core STATIC src/answer.cpp src/prompt.cpp src/config.cpp)
target_include_directories(aura_intent_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_intent_core PUBLIC aura_plugin_support)

aura_add_plugin(intent SOURCES src/plugin.cpp LIBRARIES aura_intent_core aura_model aura_eval aura_opencv)
