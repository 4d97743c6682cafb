aura_add_test(test_runtime SOURCES test_frame_source.cpp test_monitor_schedule.cpp test_operator_commands.cpp
  test_task_check.cpp test_run_outputs.cpp LIBRARIES aura_runtime)
