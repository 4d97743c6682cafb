aura_add_test(test_plugin
  SOURCES search_path_test.cpp loading_test.cpp instance_test.cpp host_services_test.cpp host_values_test.cpp
  LIBRARIES aura_plugin)
if(TARGET test_plugin)
  add_dependencies(test_plugin aura_fixture_plugins)
endif()
