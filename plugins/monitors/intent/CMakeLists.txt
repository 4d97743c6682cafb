# The intent monitor (paper §3.3.1). aura_intent_task (the task's steps and typed state
# variables, the checks on them, the run's annotations) is shared with the replay monitor; aura_intent_core
# holds the answer schema and validator, the prompt templates and the config, so tests and
# the fuzzer link them directly; the plugin wraps them behind the C ABI.
add_library(aura_intent_task STATIC src/task_model.cpp src/run.cpp)
target_include_directories(aura_intent_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_intent_task PUBLIC nlohmann_json::nlohmann_json)

add_library(aura_intent_core STATIC src/answer.cpp src/prompt.cpp src/config.cpp)
target_link_libraries(aura_intent_core PUBLIC aura_intent_task)

aura_add_plugin(intent SOURCES src/plugin.cpp LIBRARIES aura_intent_core aura_model aura_eval aura_opencv)
