if(TARGET aura_gesture_core AND TARGET aura_activity_core)
  aura_add_fuzzer(fuzz_pose_landmarks SOURCES fuzz_pose_landmarks.cpp LIBRARIES aura_gesture_core aura_activity_core)
endif()
