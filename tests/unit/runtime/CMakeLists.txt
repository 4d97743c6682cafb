aura_add_test(test_runtime SOURCES test_monitor_schedule.cpp test_operator_commands.cpp test_robot_command.cpp test_run_outputs.cpp
  test_isolated_stop.cpp LIBRARIES aura_runtime)
# test_isolated_stop: the faulty fixture executors in aura-plugin-runner.
if(TARGET test_runtime)
  add_dependencies(test_runtime aura_fixture_plugins aura-plugin-runner)
endif()
