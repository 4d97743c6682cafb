# Pose input shared by the gesture and activity monitors (paper §3.3.4-3.3.5): the hand
# landmark / body keypoint message, its parser, and the HTTP/JSON pose service client. No
# plugin of its own: aura_pose_core is linked by plugins/monitors/gesture and .../activity.
add_library(aura_pose_core STATIC src/pose_message.cpp src/http_pose_client.cpp)
target_include_directories(aura_pose_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_pose_core PUBLIC aura_json nlohmann_json::nlohmann_json
  PRIVATE aura_opencv aura_model)
set_target_properties(aura_pose_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
