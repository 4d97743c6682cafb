# The affordance monitor (paper §3.3.6): which skills are feasible now and why the others
# are not. aura_affordance_core holds the assessment so tests link it directly; it reads
# snapshots through plugins/support's SnapshotView, as the decision engine does, so both
# see one world.
add_library(aura_affordance_core STATIC src/affordance.cpp)
target_include_directories(aura_affordance_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_affordance_core PUBLIC aura_plugin_support aura_task nlohmann_json::nlohmann_json)
set_target_properties(aura_affordance_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(affordance SOURCES src/plugin.cpp LIBRARIES aura_affordance_core)
