aura_add_test(test_observed_progress
  SOURCES test_hands.cpp test_progress.cpp
  LIBRARIES aura_observed_progress_core aura_task)
