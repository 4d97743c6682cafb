# aura-host's command line, end to end, on the shipped hand-layup task.
if(NOT TARGET aura-host)
  return()
endif()
set(task ${PROJECT_SOURCE_DIR}/tasks/hand_layup)

add_test(NAME aura_host_check_hand_layup COMMAND aura-host --task ${task} --check)
set_tests_properties(aura_host_check_hand_layup PROPERTIES PASS_REGULAR_EXPRESSION "check passed")

add_test(NAME aura_host_check_program_errors
         COMMAND aura-host --task ${task} --check-program ${CMAKE_CURRENT_SOURCE_DIR}/bad.prog)
set_tests_properties(aura_host_check_program_errors PROPERTIES
  PASS_REGULAR_EXPRESSION "bad.prog:3:6: found -1 s, expected a duration")

add_test(NAME aura_host_set_unknown_monitor
         COMMAND aura-host --task ${task} --check --set workflow_config.monitors.gaze.enabled=false)
set_tests_properties(aura_host_set_unknown_monitor PROPERTIES
  PASS_REGULAR_EXPRESSION "found no \"gaze\" in workflow_config.monitors")

add_test(NAME aura_host_run_pattern
         COMMAND aura-host --task ${task} --source pattern:64x48@10:3
                 --set workflow_config.monitors.perception.enabled=false
                 --out ${CMAKE_CURRENT_BINARY_DIR}/run)
set_tests_properties(aura_host_run_pattern PROPERTIES
  PASS_REGULAR_EXPRESSION "run ended: source_end, 30 cycles")
