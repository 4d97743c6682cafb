# The replay monitor (paper Table 5, "skip intent monitor"): aura_replay_core holds the
# scheduling and noise so tests link it directly; the plugin wraps it behind the C ABI.
add_library(aura_replay_core STATIC src/replay.cpp)
target_include_directories(aura_replay_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_replay_core PUBLIC aura_plugin_support aura_eval nlohmann_json::nlohmann_json)

aura_add_plugin(replay SOURCES src/plugin.cpp LIBRARIES aura_replay_core)
