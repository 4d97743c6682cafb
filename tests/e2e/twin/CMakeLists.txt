# The main job end to end through the workspace twin: the default run's setup on
# tasks/hand_layup (perception on rendered frames, replay intent from the twin's step
# states, the hybrid engine, the prog executor on the simulated robot), its ablation, and
# deterministic offline runs of the shipped episode; tea preparation with the kettle's
# attributes from sim_poses; cuboid sorting with the hybrid engine's model over real HTTP.
# cuboid_sorting's case talks to the local OpenAI-compatible test server (a scripted model).
aura_add_test(test_e2e_twin SOURCES test_e2e_twin.cpp LIBRARIES aura_host aura_runtime aura_twin aura_eval aura_test_openai_server)
if(TARGET test_e2e_twin AND TARGET aura_plugins)
  add_dependencies(test_e2e_twin aura_plugins)
endif()

# Speed and separation monitoring: a person in the twin reaches into the arm's path.
aura_add_test(test_e2e_separation SOURCES test_e2e_separation.cpp LIBRARIES aura_host aura_runtime aura_twin)
if(TARGET test_e2e_separation AND TARGET aura_plugins)
  add_dependencies(test_e2e_separation aura_plugins)
endif()

# The README's command itself (unpaced): the default run says what is simulated, ends at the
# terminal step and scores against the twin's expert track.
if(TARGET aura-host)
  aura_add_cli_test(aura_host_default_run RC 0
    MATCH "simulated: the workspace twin.*run ended: terminal.*A-Score vs the twin's expert track"
    COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/hand_layup --speed 0
            --out ${CMAKE_CURRENT_BINARY_DIR}/default_run)
  # tea_preparation's profile asks a model for intent; with nothing listening at its endpoint
  # the default run lets the observed_progress monitor (intent from the frames) stand in,
  # says so, and the robot still helps.
  aura_add_cli_test(aura_host_default_run_without_model RC 0
    MATCH "nothing answers at model endpoint \"default\".*observed_progress monitor \\(intent from the frames, no model\\) stands in.*intent:    perception.*run ended: terminal.*skills run: 6"
    COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/tea_preparation --speed 0
            --set model_endpoints.default.base_url=http://127.0.0.1:9/v1
            --out ${CMAKE_CURRENT_BINARY_DIR}/default_run_tea)
  # cuboid_sorting's default run with nothing at its model endpoint: intent from the frames
  # (observed_progress), and the engine's planner sorts the four cuboids the person leaves;
  # then the same with the oracle replay (offline runs are deterministic: both A-Scores the
  # README quotes are pinned).
  aura_add_cli_test(aura_host_default_run_cuboid_without_model RC 0
    MATCH "intent:    perception.*fallback:planner.*run ended: terminal.*skills run: 4.*A-Score vs the twin's expert track: 0\\.938 "
    COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/cuboid_sorting --speed 0
            --set model_endpoints.default.base_url=http://127.0.0.1:9/v1
            --out ${CMAKE_CURRENT_BINARY_DIR}/default_run_cuboid)
  aura_add_cli_test(aura_host_default_run_cuboid_oracle RC 0
    MATCH "intent:    oracle.*fallback:planner.*run ended: terminal.*skills run: 4.*A-Score vs the twin's expert track: 0\\.948 "
    COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/cuboid_sorting --speed 0 --intent oracle
            --set model_endpoints.default.base_url=http://127.0.0.1:9/v1
            --out ${CMAKE_CURRENT_BINARY_DIR}/default_run_cuboid_oracle)
  # --intent noisy: the replay monitor on the twin's step states, delayed, jittered, with
  # drops and confidence 0.8 (host_run.hpp kNoisyReplayConfig); each task's figure pinned
  # beside the perception and oracle ones the README quotes (deterministic offline runs).
  set(no_model --set model_endpoints.default.base_url=http://127.0.0.1:9/v1)
  foreach(run IN ITEMS hand_layup hand_layup_seed3 tea_preparation cuboid_sorting)
    set(args)
    set(task ${run})
    if(run STREQUAL "hand_layup")
      set(score "0\\.844")
    elseif(run STREQUAL "hand_layup_seed3")
      set(task hand_layup)
      set(args --seed 3)
      set(score "0\\.835")
    elseif(run STREQUAL "tea_preparation")
      set(args ${no_model})
      set(score "0\\.696")
    else()
      set(args ${no_model})
      set(score "0\\.839")
    endif()
    aura_add_cli_test(aura_host_default_run_noisy_${run} RC 0
      MATCH "intent: noisy \\(the replay monitor.*intent:    noisy.*run ended: terminal.*A-Score vs the twin's expert track: ${score} "
      COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/${task} --speed 0 --intent noisy ${args}
              --out ${CMAKE_CURRENT_BINARY_DIR}/default_run_noisy_${run})
  endforeach()
  aura_add_cli_test(aura_host_generate_episode RC 0 EXPECT "4 expert interventions"
    COMMAND aura-host --task ${PROJECT_SOURCE_DIR}/tasks/hand_layup --generate-episode
            ${CMAKE_CURRENT_BINARY_DIR}/episode --seed 7 --source twin:fps=2)
endif()

# The planned path in a run's outputs: shelf_planned started by a timer rule.
aura_add_test(test_e2e_planned_run SOURCES test_e2e_planned_run.cpp LIBRARIES aura_host aura_runtime aura_twin)
if(TARGET test_e2e_planned_run AND TARGET aura_plugins)
  add_dependencies(test_e2e_planned_run aura_plugins)
endif()
