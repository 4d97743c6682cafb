aura_add_test(test_sim_poses
  SOURCES test_pose_mapper.cpp test_sim_poses_plugin.cpp test_human_keypoints.cpp
  LIBRARIES aura_sim_poses_core Aura::sdk Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_sim_poses)
  add_dependencies(test_sim_poses aura_plugin_sim_poses)  # the plugin test dlopens it
endif()
