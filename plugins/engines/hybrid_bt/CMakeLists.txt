# hybrid_bt: the decision engine of paper §3.5.2 (docs/decision-engine.md).
# aura_hybrid_bt_core holds the compiler, the engine (the tick, its gates and the trace
# writer) and the model prompt; the plugin, the tests, the benchmark and aura-host (--tree)
# link it.
add_library(aura_hybrid_bt_core STATIC
  src/config.cpp
  src/decision.cpp
  src/engine.cpp
  src/gates.cpp
  src/interruption.cpp
  src/model_prompt.cpp
  src/planner.cpp
  src/tick.cpp
  src/tick_dialogue.cpp
  src/tick_model.cpp
  src/tick_planner.cpp
  src/trace_plan.cpp
  src/trace_writer.cpp
  src/tree.cpp)
target_include_directories(aura_hybrid_bt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_hybrid_bt_core PUBLIC aura_decision aura_plugin_support aura_task aura_json nlohmann_json::nlohmann_json)

aura_add_plugin(hybrid_bt SOURCES src/plugin.cpp LIBRARIES aura_hybrid_bt_core)
