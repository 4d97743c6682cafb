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

# The same for skill executors and decision engines: the real prog executor and hybrid
# engine isolated (identical outputs), and faulty fixtures of both kinds.
aura_add_test(test_e2e_isolated_kinds SOURCES test_e2e_isolated_kinds.cpp LIBRARIES aura_host aura_runtime aura_twin)
if(TARGET test_e2e_isolated_kinds)
  set_tests_properties(test_e2e_isolated_kinds PROPERTIES TIMEOUT 600)
  add_dependencies(test_e2e_isolated_kinds aura_fixture_plugins aura-plugin-runner)
  if(TARGET aura_plugins)
    add_dependencies(test_e2e_isolated_kinds aura_plugins)
  endif()
endif()
