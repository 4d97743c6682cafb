aura_add_test(test_monitors_activity
  SOURCES test_activity.cpp
  LIBRARIES aura_activity_core aura_opencv Boost::headers Threads::Threads)
