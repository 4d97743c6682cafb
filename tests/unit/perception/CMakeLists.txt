aura_add_test(test_perception
  SOURCES test_tracker.cpp
  LIBRARIES aura_perception_core)
