# The performance monitor (paper §3.3.6): running skills against their estimated duration,
# and after completion whether perception observes the skill's effects.
# aura_performance_core holds the tracker so tests link it directly.
add_library(aura_performance_core STATIC src/tracker.cpp)
target_include_directories(aura_performance_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_performance_core PUBLIC aura_plugin_support aura_task nlohmann_json::nlohmann_json)
set_target_properties(aura_performance_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(performance SOURCES src/plugin.cpp LIBRARIES aura_performance_core)
