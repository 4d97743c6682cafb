# The gesture monitor (paper §3.3.5): hand landmarks -> Open_Palm / Pointing_Up / Thumb_Up /
# Victory / none, with hysteresis, as gesture events and a latched safety stop.
# aura_gesture_core holds the logic so tests link it directly.
add_library(aura_gesture_core STATIC src/classifier.cpp src/gesture_monitor.cpp)
target_include_directories(aura_gesture_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_gesture_core PUBLIC aura_pose_core nlohmann_json::nlohmann_json)
set_target_properties(aura_gesture_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(gesture SOURCES src/plugin.cpp LIBRARIES aura_gesture_core)
