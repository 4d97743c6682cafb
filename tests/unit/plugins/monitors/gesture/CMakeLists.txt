aura_add_test(test_monitors_gesture
  SOURCES test_gesture.cpp
  LIBRARIES aura_gesture_core aura_opencv Boost::headers Threads::Threads)
