aura_add_test(test_engine
  SOURCES test_affordance_gate.cpp test_interruption.cpp test_branches.cpp test_determinism.cpp test_model.cpp test_parameters.cpp test_planner.cpp test_plugin.cpp test_trace.cpp test_tree.cpp
  LIBRARIES aura_hybrid_bt_core aura_world aura_plugin)
if(TARGET test_engine)
  add_dependencies(test_engine aura_plugin_hybrid_bt)
endif()

# No leak of the expert (paper §5.4): the shipped episode replayed into the engine's prompt.
aura_add_test(test_engine_no_leak
  SOURCES test_no_leak.cpp
  LIBRARIES aura_hybrid_bt_core aura_replay_core aura_world aura_task)

# The model path over a real socket: the real ModelService against the model area's local
# OpenAI-compatible test server (tests/unit/model/fake_openai_server.cpp).
if(TARGET aura_test_openai_server)
  aura_add_test(test_engine_model_http
    SOURCES test_model_http.cpp
    LIBRARIES aura_hybrid_bt_core aura_world aura_plugin aura_test_openai_server)
  if(TARGET test_engine_model_http)
    add_dependencies(test_engine_model_http aura_plugin_hybrid_bt)
  endif()
endif()

# The robot's question answered by voice: espeak-ng (aura_voice) and PocketSphinx (the sound
# monitor's recognizer) around the engine.
if(TARGET aura_voice AND TARGET aura_sound_core)
  aura_add_test(test_engine_dialogue SOURCES test_dialogue.cpp
    LIBRARIES aura_hybrid_bt_core aura_world aura_plugin aura_sound_core aura_voice)
endif()
