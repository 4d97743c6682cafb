aura_add_test(test_action
  SOURCES test_kinematics.cpp
  LIBRARIES aura_action)
