# The sim_poses monitor (paper §4.3.2): simulator object poses to locations and stacking.
# aura_sim_poses_core holds the mapping so tests and the fuzzer link it directly.
add_library(aura_sim_poses_core STATIC src/pose_mapper.cpp src/human_keypoints.cpp)
target_include_directories(aura_sim_poses_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_sim_poses_core PUBLIC aura_plugin_support nlohmann_json::nlohmann_json)
set_target_properties(aura_sim_poses_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(sim_poses SOURCES src/plugin.cpp LIBRARIES aura_sim_poses_core)
