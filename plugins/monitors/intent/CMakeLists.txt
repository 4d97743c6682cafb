# The intent monitor (paper §3.3.1). aura_intent_task (the task's steps and typed state
# variables, and the checks on them) is shared with the replay monitor.
add_library(aura_intent_task STATIC src/task_model.cpp)
target_include_directories(aura_intent_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_intent_task PUBLIC nlohmann_json::nlohmann_json)
