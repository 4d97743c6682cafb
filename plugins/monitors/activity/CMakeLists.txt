# The activity monitor (paper §3.3.4): body keypoints -> an activity gate for slow monitors
# (the intent monitor's "gate": "extensions.activity.active"). aura_activity_core holds the
# logic so tests link it directly.
add_library(aura_activity_core STATIC src/activity_gate.cpp)
target_include_directories(aura_activity_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_activity_core PUBLIC aura_pose_core nlohmann_json::nlohmann_json)
set_target_properties(aura_activity_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(activity SOURCES src/plugin.cpp LIBRARIES aura_activity_core)
