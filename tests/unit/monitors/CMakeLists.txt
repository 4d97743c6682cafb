# The monitors of issue #13: pose input, gesture (and its plugin through the host loader).
aura_add_test(test_monitors_gesture
  SOURCES test_pose_message.cpp test_gesture.cpp test_pose_http.cpp
  LIBRARIES aura_gesture_core aura_opencv Boost::headers Threads::Threads)
