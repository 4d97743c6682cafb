# The REST API over real sockets on a real live run of tasks/hand_layup.
aura_add_test(test_api_server SOURCES test_api_server.cpp LIBRARIES aura_api)
if(TARGET test_api_server)
  add_dependencies(test_api_server aura_plugins)
  set_tests_properties(test_api_server PROPERTIES TIMEOUT 120)
  if(TARGET aura_plugin_sound)
    target_compile_definitions(test_api_server PRIVATE AURA_SOUND_PLUGIN=1)
    # sphinxbase's known JSGF leak (tests/support/lsan.supp) is matched by module name; linked
    # here, the library stays loaded after the sound plugin is unloaded, so LSan still can.
    target_link_libraries(test_api_server PRIVATE -Wl,--push-state,--no-as-needed sphinxbase -Wl,--pop-state)
  endif()
endif()

# Manual skill triggers: the engine's gates, force with a reason, bounded parameters.
aura_add_test(test_api_triggers SOURCES test_api_triggers.cpp LIBRARIES aura_api)
if(TARGET test_api_triggers)
  add_dependencies(test_api_triggers aura_plugins)
  set_tests_properties(test_api_triggers PROPERTIES TIMEOUT 120)
endif()

# The API's hardening: Host check, reads behind the token, framing, limits, accept back-off.
aura_add_test(test_api_limits SOURCES test_api_limits.cpp LIBRARIES aura_api)
if(TARGET test_api_limits)
  set_tests_properties(test_api_limits PROPERTIES TIMEOUT 60)
endif()

# aura-host's --http flags refuse bad values before anything starts.
if(TARGET aura-host)
  set(task ${PROJECT_SOURCE_DIR}/tasks/hand_layup)
  aura_add_cli_test(aura_host_http_bad_address RC 2
    EXPECT "--http 127.0.0.1:http: found port \"http\", expected HOST:PORT"
    COMMAND aura-host --task ${task} --source pattern:64x48@10:1 --http 127.0.0.1:http)
  aura_add_cli_test(aura_host_http_token_env_unset RC 2
    EXPECT "the environment variable AURA_TEST_NO_SUCH_TOKEN is not set or empty"
    COMMAND ${CMAKE_COMMAND} -E env --unset=AURA_TEST_NO_SUCH_TOKEN
            $<TARGET_FILE:aura-host> --task ${task} --source pattern:64x48@10:1 --http 127.0.0.1:0
            --http-token-env AURA_TEST_NO_SUCH_TOKEN)
  aura_add_cli_test(aura_host_http_token_too_short RC 2
    MATCH "the token has 3 characters. at least 16 are required"
    COMMAND ${CMAKE_COMMAND} -E env AURA_TEST_SHORT_TOKEN=abc
            $<TARGET_FILE:aura-host> --task ${task} --source pattern:64x48@10:1 --http 127.0.0.1:0
            --http-token-env AURA_TEST_SHORT_TOKEN)
  # A short run with the server up: it prints the address and a generated token once.
  aura_add_cli_test(aura_host_http_prints_token RC 0
    MATCH "api token: [0-9a-f]+  \\(requests need \"Authorization: Bearer"
    COMMAND aura-host --task ${task} --source pattern:64x48@10:1 --http 127.0.0.1:0
            --set workflow_config.monitors.perception.enabled=false)
endif()

# The robot-level External Control API: moves, gripper, teach-in and their gates.
aura_add_test(test_api_robot SOURCES test_api_robot.cpp LIBRARIES aura_api)
if(TARGET test_api_robot)
  add_dependencies(test_api_robot aura_plugins)
  set_tests_properties(test_api_robot PROPERTIES TIMEOUT 180)
endif()
