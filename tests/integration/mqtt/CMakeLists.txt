# MQTT (issue #22) with a real Mosquitto broker each test starts (tests/support/mosquitto_broker.hpp).
# The mqtt monitor's message logic needs no broker.
aura_add_test(test_remote_evidence SOURCES test_remote_evidence.cpp test_clock_sync.cpp LIBRARIES aura_mqtt_monitor_core)

find_program(AURA_MOSQUITTO mosquitto PATHS /usr/sbin)
if(NOT AURA_MOSQUITTO)
  message(STATUS "mqtt tests skipped: no mosquitto broker (scripts/setup.sh installs it)")
  return()
endif()

aura_add_test(test_mqtt_client SOURCES test_mqtt_client.cpp LIBRARIES aura_mqtt)
if(TARGET test_mqtt_client)
  target_include_directories(test_mqtt_client PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  set_tests_properties(test_mqtt_client PROPERTIES TIMEOUT 300 ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
endif()

# The mqtt monitor plugin with clock_sync and the example ping answerer.
aura_add_test(test_mqtt_clock_sync SOURCES test_mqtt_clock_sync.cpp LIBRARIES aura_mqtt aura_plugin)
if(TARGET test_mqtt_clock_sync)
  target_include_directories(test_mqtt_clock_sync PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  set_tests_properties(test_mqtt_clock_sync PROPERTIES TIMEOUT 120 ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
  if(TARGET aura_plugins)
    add_dependencies(test_mqtt_clock_sync aura_plugins)
  endif()
endif()

aura_add_test(test_mqtt_tls SOURCES test_mqtt_tls.cpp LIBRARIES aura_mqtt aura_mqtt_monitor_core)
if(TARGET test_mqtt_tls)
  target_include_directories(test_mqtt_tls PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  set_tests_properties(test_mqtt_tls PROPERTIES TIMEOUT 300 ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
endif()

aura_add_test(test_mqtt_cells SOURCES test_mqtt_cells.cpp LIBRARIES aura_mqtt nlohmann_json::nlohmann_json)
if(TARGET test_mqtt_cells AND TARGET aura-host)
  add_dependencies(test_mqtt_cells aura-host aura_plugins)
  target_include_directories(test_mqtt_cells PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(test_mqtt_cells PRIVATE AURA_HOST_EXE="$<TARGET_FILE:aura-host>")
  # Alone: under a parallel ctest on 2 cores one CI run saw a host end with 1 (an error or a
  # monitor past its stop deadline) instead of 130 after SIGINT; not reproduced alone (4/4).
  set_tests_properties(test_mqtt_cells PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
endif()

# aura-site, the site dashboard, as a child process against the broker.
aura_add_test(test_site_dashboard SOURCES test_site_dashboard.cpp LIBRARIES aura_mqtt nlohmann_json::nlohmann_json Boost::headers)
if(TARGET test_site_dashboard AND TARGET aura-site)
  add_dependencies(test_site_dashboard aura-site)
  target_include_directories(test_site_dashboard PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(test_site_dashboard PRIVATE AURA_SITE_EXE="$<TARGET_FILE:aura-site>")
  set_tests_properties(test_site_dashboard PROPERTIES TIMEOUT 120 ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
endif()

aura_add_test(test_mqtt_tls_cell SOURCES test_mqtt_tls_cell.cpp LIBRARIES aura_mqtt nlohmann_json::nlohmann_json)
if(TARGET test_mqtt_tls_cell AND TARGET aura-host)
  add_dependencies(test_mqtt_tls_cell aura-host aura_plugins)
  target_include_directories(test_mqtt_tls_cell PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(test_mqtt_tls_cell PRIVATE AURA_HOST_EXE="$<TARGET_FILE:aura-host>")
  set_tests_properties(test_mqtt_tls_cell PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE ENVIRONMENT "PATH=/usr/sbin:$ENV{PATH}")
endif()
