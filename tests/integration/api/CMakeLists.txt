# The REST API over real sockets on a real live run of tasks/hand_layup.
aura_add_test(test_api_server SOURCES test_api_server.cpp LIBRARIES aura_api)
if(TARGET test_api_server)
  add_dependencies(test_api_server aura_plugins)
  set_tests_properties(test_api_server PROPERTIES TIMEOUT 120)
endif()
