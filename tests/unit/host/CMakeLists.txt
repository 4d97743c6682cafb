# The host area: aura-host's plugin commands (--list-plugins, the plugin-only --check), what
# --check finds beyond the loader, and the task summary and DAG rendering.
aura_add_test(test_host SOURCES test_host_commands.cpp test_task_check.cpp test_task_report.cpp
  LIBRARIES aura_host aura_task)
if(TARGET test_host)
  target_include_directories(test_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../plugin)
  add_dependencies(test_host aura_fixture_plugins)
endif()
