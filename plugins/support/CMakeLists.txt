# The in-tree plugins' support (linked by plugins/, never by the core; headers under
# auraplug/, the in-tree plugins' prefix: docs/plugin-guide.md).
# aura_plugin_support: parse-or-throw of JSON texts, the run's facts (read_run), the output
# log, the BGR view of a frame, the typed task, the task model the intent and replay
# monitors share, and the SnapshotView the engine and the affordance monitor read the
# world with.
add_library(aura_plugin_support STATIC
  src/json.cpp
  src/run.cpp
  src/output_log.cpp
  src/frame.cpp
  src/task.cpp
  src/task_model.cpp)
target_include_directories(aura_plugin_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_plugin_support PUBLIC Aura::sdk aura_json aura_task aura_opencv nlohmann_json::nlohmann_json)
set_target_properties(aura_plugin_support PROPERTIES POSITION_INDEPENDENT_CODE ON)

# aura_pose_core: pose input shared by the gesture and activity monitors (paper
# §3.3.4-3.3.5): the hand landmark / body keypoint message, its parser, the HTTP/JSON pose
# service client, the monitors' input config and the pose-monitor plugin shell
# (auraplug/pose/pose_monitor.hpp).
add_library(aura_pose_core STATIC src/pose/pose_message.cpp src/pose/http_pose_client.cpp src/pose/pose_input.cpp)
target_include_directories(aura_pose_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_pose_core PUBLIC aura_plugin_support aura_json nlohmann_json::nlohmann_json
  PRIVATE aura_opencv aura_model)
set_target_properties(aura_pose_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
