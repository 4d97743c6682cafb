aura_add_test(test_plugin
  SOURCES search_path_test.cpp loading_test.cpp instance_test.cpp host_services_test.cpp host_values_test.cpp
  LIBRARIES aura_plugin)
if(TARGET test_plugin)
  add_dependencies(test_plugin aura_fixture_plugins)
endif()

# Process isolation: the fixture monitors (and the faulty ones) in aura-plugin-runner.
aura_add_test(test_plugin_isolation SOURCES isolation_test.cpp isolation_kinds_test.cpp LIBRARIES aura_plugin)
if(TARGET test_plugin_isolation)
  add_dependencies(test_plugin_isolation aura_fixture_plugins aura-plugin-runner)
endif()
