# aura_world: the shared world model (paper §3.4): scene graph, reducers, evidence fold,
# change digest, snapshots, and the adapter over a loaded task.
add_library(aura_world STATIC
  value.cpp
  world_spec.cpp
  field_table.cpp
  evidence.cpp
  snapshot.cpp
  world_model.cpp
  task_adapter.cpp)
target_include_directories(aura_world PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_world PUBLIC aura_task nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
target_link_libraries(aura_core INTERFACE aura_world)
