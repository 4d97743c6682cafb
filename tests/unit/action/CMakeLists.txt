aura_add_test(test_action
  SOURCES test_kinematics.cpp test_program.cpp
  LIBRARIES aura_action)
