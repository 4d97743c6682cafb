aura_add_test(test_action
  SOURCES test_check.cpp test_kinematics.cpp test_named_positions.cpp test_program.cpp test_sim_robot.cpp test_interpreter.cpp
  LIBRARIES aura_action)
