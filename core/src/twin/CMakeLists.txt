# aura_twin: the workspace twin -- a scripted performer, the twin's own UR5, the top-down
# renderer, the "twin" frame source and episode generation (docs/twin.md).
add_library(aura_twin STATIC
  episode.cpp
  hand_animation.cpp
  human_keypoints.cpp
  person_view.cpp
  renderer.cpp
  robot.cpp
  robot_planning.cpp
  script.cpp
  source.cpp
  twin.cpp)
target_include_directories(aura_twin PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_twin PUBLIC aura_source aura_task aura_action aura_json aura_opencv
  nlohmann_json::nlohmann_json spdlog::spdlog)
target_link_libraries(aura_core INTERFACE aura_twin)
