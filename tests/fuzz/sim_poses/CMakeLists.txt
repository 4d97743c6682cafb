if(TARGET aura_sim_poses_core)
  aura_add_fuzzer(fuzz_pose_message SOURCES fuzz_pose_message.cpp LIBRARIES aura_sim_poses_core)
endif()
