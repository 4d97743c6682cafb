aura_add_test(test_runtime SOURCES test_monitor_schedule.cpp test_operator_commands.cpp test_robot_command.cpp test_run_outputs.cpp
  LIBRARIES aura_runtime)
