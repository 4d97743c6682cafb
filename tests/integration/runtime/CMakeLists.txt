# The runtime's integration test: test plugins of every kind over a generated video.
set(RUNTIME_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/fixtures/runtime_plugins)
set(runtime_test_plugins)
foreach(pair rt_counting:CountingMonitor rt_sleepy:SleepyMonitor rt_failing:FailingMonitor
             rt_hazard:HazardMonitor rt_hanging:HangingMonitor rt_flood:FloodMonitor
             rt_engine:TestEngine rt_executor:TimedExecutor)
  string(REPLACE ":" ";" parts ${pair})
  list(GET parts 0 name)
  list(GET parts 1 class)
  add_library(aura_runtime_test_${name} MODULE plugins/runtime_test_plugins.cpp)
  target_link_libraries(aura_runtime_test_${name} PRIVATE Aura::sdk nlohmann_json::nlohmann_json)
  target_compile_definitions(aura_runtime_test_${name} PRIVATE RUNTIME_TEST_PLUGIN=${class})
  set_target_properties(aura_runtime_test_${name} PROPERTIES
    OUTPUT_NAME aura_${name} PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${RUNTIME_TEST_PLUGIN_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  list(APPEND runtime_test_plugins aura_runtime_test_${name})
endforeach()

aura_add_test(test_runtime_cycle SOURCES test_runtime_cycle.cpp LIBRARIES aura_runtime)
if(TARGET test_runtime_cycle)
  add_dependencies(test_runtime_cycle ${runtime_test_plugins})
  target_compile_definitions(test_runtime_cycle PRIVATE
    RUNTIME_TEST_PLUGIN_DIR="${RUNTIME_TEST_PLUGIN_DIR}"
    RUNTIME_TEST_TASK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/task")
  set_tests_properties(test_runtime_cycle PROPERTIES TIMEOUT 300)
endif()

aura_add_test(test_runtime_safety SOURCES test_runtime_safety.cpp LIBRARIES aura_runtime)
if(TARGET test_runtime_safety)
  add_dependencies(test_runtime_safety ${runtime_test_plugins} aura-host)
  target_compile_definitions(test_runtime_safety PRIVATE
    RUNTIME_TEST_PLUGIN_DIR="${RUNTIME_TEST_PLUGIN_DIR}"
    RUNTIME_TEST_TASK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/task"
    AURA_HOST_EXE="$<TARGET_FILE:aura-host>")
  set_tests_properties(test_runtime_safety PROPERTIES TIMEOUT 300)
endif()

aura_add_test(test_run_end SOURCES test_run_end.cpp LIBRARIES nlohmann_json::nlohmann_json)
if(TARGET test_run_end)
  add_dependencies(test_run_end aura-host aura_plugins ${runtime_test_plugins})
  target_compile_definitions(test_run_end PRIVATE AURA_HOST_EXE="$<TARGET_FILE:aura-host>"
    RUNTIME_TEST_PLUGIN_DIR="${RUNTIME_TEST_PLUGIN_DIR}")
  set_tests_properties(test_run_end PROPERTIES TIMEOUT 300)
endif()

aura_add_test(test_evidence_limits SOURCES test_evidence_limits.cpp LIBRARIES aura_runtime)
if(TARGET test_evidence_limits)
  add_dependencies(test_evidence_limits ${runtime_test_plugins})
  target_compile_definitions(test_evidence_limits PRIVATE
    RUNTIME_TEST_PLUGIN_DIR="${RUNTIME_TEST_PLUGIN_DIR}"
    RUNTIME_TEST_TASK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/task")
  set_tests_properties(test_evidence_limits PROPERTIES TIMEOUT 300)
endif()

# Interrupting a skill: the real hybrid_bt engine's reactive rule over the timed executor.
aura_add_test(test_runtime_interrupt SOURCES test_runtime_interrupt.cpp LIBRARIES aura_runtime)
if(TARGET test_runtime_interrupt)
  add_dependencies(test_runtime_interrupt ${runtime_test_plugins} aura_plugin_hybrid_bt)
  target_compile_definitions(test_runtime_interrupt PRIVATE
    RUNTIME_TEST_PLUGIN_DIR="${RUNTIME_TEST_PLUGIN_DIR}"
    RUNTIME_TEST_TASK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/task")
  set_tests_properties(test_runtime_interrupt PROPERTIES TIMEOUT 300)
endif()
