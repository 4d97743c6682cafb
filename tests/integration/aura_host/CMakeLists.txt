# aura-host's command line, end to end, on the shipped hand-layup task.
if(NOT TARGET aura-host)
  return()
endif()
set(task ${PROJECT_SOURCE_DIR}/tasks/hand_layup)

aura_add_cli_test(aura_host_check_hand_layup RC 0 EXPECT "check passed" COMMAND aura-host --task ${task} --check)

# The other shipped tasks and profiles load, and every plugin they name loads and accepts
# its config (issue #3: all three tasks pass --check).
function(aura_host_check_test id task)
  aura_add_cli_test(aura_host_check_${id} RC 0 EXPECT "check passed" REFUSE "error:"
                    COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/${task} ${ARGN} --check)
endfunction()
aura_host_check_test(tea_preparation tea_preparation)
aura_host_check_test(cuboid_sorting cuboid_sorting)
aura_host_check_test(cuboid_stacking cuboid_sorting --profile stacking)
aura_host_check_test(cuboid_selective_retrieval cuboid_sorting --profile selective_retrieval)

aura_add_cli_test(aura_host_check_program_errors RC 1 EXPECT "bad.prog:3:6: found -1 s, expected a duration"
                  COMMAND aura-host --task ${task} --check-program ${CMAKE_CURRENT_SOURCE_DIR}/bad.prog)

aura_add_cli_test(aura_host_set_unknown_monitor RC 1 EXPECT "found no \"gaze\" in workflow_config.monitors"
                  COMMAND aura-host --task ${task} --check --set workflow_config.monitors.gaze.enabled=false)

# A separation block with its fields missing: each named with the profile's file and entry.
aura_add_cli_test(aura_host_check_bad_separation RC 1
  MATCH "task_profile.json: /workflow_config/skill_executors/0/config/separation: invalid config for plugin .prog.: missing required field .reaction_time_s."
  COMMAND aura-host --task ${task} --check --set "workflow_config.skill_executors.prog.config.separation={}")

aura_add_cli_test(aura_host_run_pattern RC 0 EXPECT "run ended: source_end, 30 cycles"
                  COMMAND aura-host --task ${task} --source pattern:64x48@10:3
                          --set workflow_config.monitors.perception.enabled=false
                          --out ${CMAKE_CURRENT_BINARY_DIR}/run)

# aura-host's output must hold each expected text and its exit code be `rc` ("|"-separated
# arguments; aura_add_cli_test in cmake/AuraTesting.cmake).
function(aura_host_expect_test name rc args)
  string(REPLACE "|" ";" arg_list "${args}")
  aura_add_cli_test(${name} RC ${rc} EXPECT ${ARGN} COMMAND aura-host ${arg_list})
endfunction()
set(fixtures ${PROJECT_SOURCE_DIR}/tests/fixtures/tasks)

# --tree: the engine describes itself (ABI 1.4 describe): the compiled tree as text, then DOT.
aura_host_expect_test(aura_host_tree 0 "--task|${task}|--tree"
  "selector hand_layup (mode hybrid)" "  1 safety  [first rule that holds wins]"
  "  2 reactive  [first rule whose trigger and condition hold wins]"
  "  3 dispatch  [robot idle; exactly one eligible skill → EXECUTE_ACTION; two or more → conflict]"
  "digraph hybrid_bt {")

# Programs go through the real .prog parser at --check: each mistake with its file:line:column.
aura_host_expect_test(aura_host_check_broken_programs 1 "--task|${fixtures}/broken_programs|--check"
  "broken_programs/programs/unclosed_paren.prog:2:6: found an unclosed '(', expected ')'"
  "broken_programs/programs/wrong_direction.prog:3:20: found 'sideways', expected up, down, left, right, forward, back or [dx, dy, dz]"
  "broken_programs/programs/unknown_instruction.prog:2:1: unknown instruction 'jump'"
  "check failed: 3 error(s)")

# No monitor provides step states although the engine dispatches after a step: --check
# fails saying so, and a run says so at start (and still runs to its end).
set(no_steps_message "no enabled monitor provides step states (a workflow_config monitor with \"step_states\": true), but the decision engine dispatches wave_back after DAG steps complete")
aura_host_expect_test(aura_host_check_no_step_states 1 "--task|${fixtures}/no_step_states|--check"
  "error: ${fixtures}/no_step_states/task_profile.json: /workflow_config/monitors: ${no_steps_message}"
  "check failed: 1 error(s)")
aura_host_expect_test(aura_host_run_warns_no_step_states 0
  "--task|${fixtures}/no_step_states|--source|pattern:32x24@5:1"
  "  warning:   ${no_steps_message}" "run ended: source_end")
# The same on the twin when --source names it (the default-run policy, which enables replay,
# applies only without --source): the run says so at start.
aura_host_expect_test(aura_host_run_twin_source_warns_no_step_states 0
  "--task|${task}|--source|twin:seed=3|--speed|0|--max-cycles|3"
  "  warning:   no enabled monitor provides step states" "run ended: max_cycles")
# hand_layup as written has its observed_progress and replay entries disabled: --check passes
# (the default run enables observed_progress) and says that only the default run has step states.
aura_host_expect_test(aura_host_check_default_run_step_states 0 "--task|${task}|--check"
  "step states: from observed_progress in the default run (no --source) only" "check passed")

# --intent: the default run's source; with --source it is refused, not ignored.
aura_host_expect_test(aura_host_intent_with_source_refused 2 "--task|${task}|--source|twin|--intent|oracle"
  "error: --intent: applies to the embedded default run (no --source)")
# observed_progress's config is checked against the task when it is created: a cue that is
# neither a zone nor a scene object is refused with its pointer.
aura_host_expect_test(aura_host_check_observed_progress_bad_cue 1
  "--task|${task}|--check|--set|workflow_config.monitors.observed_progress.enabled=true|--set|workflow_config.monitors.observed_progress.config.steps.add_resin.cues.0=resin_botle"
  "observed_progress config: /steps/add_resin/cues/0: \"resin_botle\" is neither a zone with a center_px nor an object of the scene"
  "check failed")

# --stdin: a line starting with / is an operator command; an unknown one is an error, not an
# utterance; /recover on the twin says there is nothing to clear.
aura_add_cli_test(aura_host_stdin_operator_commands RC 0
  MATCH "unknown operator command '/reboot'.*stdin: /recover: prog: nothing to clear: the simulated twin"
  COMMAND sh -c "printf '/reboot\\n/recover\\n' | \"$<TARGET_FILE:aura-host>\" --task ${task} --source pattern:64x48@10:3 --live --stdin --set workflow_config.monitors.perception.enabled=false 2>&1")

# Every motion is checked at --check (issue #20): a shelf board between two taught positions;
# the joint move through it is refused with the program, line, segment, the two bodies and
# the clearance, the move over it passes. --check-program says the same of the one file.
aura_host_expect_test(aura_host_check_shelf_in_the_way 1 "--task|${fixtures}/shelf_in_the_way|--check"
  "shelf_in_the_way/programs/sweep_through.prog:4:1: program sweep_through, segment 2 (movej(right_of_shelf)): wrist_2 collides with shelf (clearance -0.00"
  "  motions: 1 error(s): 5 motion(s) in 2 run(s) against collision_scene.json"
  "check failed: 1 error(s)")
aura_host_expect_test(aura_host_check_program_shelf 1
  "--task|${fixtures}/shelf_in_the_way|--check-program|${fixtures}/shelf_in_the_way/programs/sweep_through.prog"
  "sweep_through.prog:4:1: program sweep_through, segment 2 (movej(right_of_shelf)): wrist_2 collides with shelf")
aura_host_expect_test(aura_host_check_program_around_shelf 0
  "--task|${fixtures}/shelf_in_the_way|--check-program|${fixtures}/shelf_in_the_way/programs/go_around.prog")
# The shipped tasks' motion lines: every run clear of the scene derived from the twin.
aura_host_expect_test(aura_host_check_motions_cuboid 0 "--task|${PROJECT_SOURCE_DIR}/tasks/cuboid_sorting|--check"
  "  motions: all clear: " "against twin.json regions, least clearance 0.0")
# The same shelf and move with plan=true (issue #20): --check plans round the board with
# OMPL and passes.
aura_host_expect_test(aura_host_check_shelf_planned 0 "--task|${fixtures}/shelf_planned|--check" "check passed")
