# Recovery from a protective stop through the runtime: the prog executor on the fake UR
# controller of tests/unit/action, the hybrid_bt engine, and a test cell monitor.
set(RECOVERY_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/fixtures/recovery_plugins)
add_library(aura_recovery_cell_monitor MODULE cell_monitor.cpp)
target_link_libraries(aura_recovery_cell_monitor PRIVATE Aura::sdk)
set_target_properties(aura_recovery_cell_monitor PROPERTIES
  OUTPUT_NAME aura_recovery_cell PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${RECOVERY_TEST_PLUGIN_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

aura_add_test(test_recovery
  SOURCES test_recovery.cpp ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_controller.cpp
          ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_wire.cpp
  LIBRARIES aura_runtime aura_action)
if(TARGET test_recovery)
  target_include_directories(test_recovery PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/action)
  add_dependencies(test_recovery aura_recovery_cell_monitor aura_plugin_prog aura_plugin_hybrid_bt)
  target_compile_definitions(test_recovery PRIVATE
    RECOVERY_TEST_PLUGIN_DIR="${RECOVERY_TEST_PLUGIN_DIR}"
    RECOVERY_TEST_TASK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/task")
  set_tests_properties(test_recovery PROPERTIES TIMEOUT 120)
endif()
