# Process isolation in a full twin run: the hand-layup default run with one more monitor,
# a fixture that segfaults, aborts, hangs or leaks, isolated in aura-plugin-runner.
aura_add_test(test_e2e_isolation SOURCES test_e2e_isolation.cpp LIBRARIES aura_host aura_runtime aura_twin)
if(TARGET test_e2e_isolation)
  set_tests_properties(test_e2e_isolation PROPERTIES TIMEOUT 300)
  add_dependencies(test_e2e_isolation aura_fixture_plugins aura-plugin-runner)
  if(TARGET aura_plugins)
    add_dependencies(test_e2e_isolation aura_plugins)
  endif()
endif()
