# The main job end to end through the workspace twin: the default run's setup on
# tasks/hand_layup (perception on rendered frames, replay intent from the twin's step
# states, the hybrid engine, the prog executor on the simulated robot), its ablation, and
# deterministic offline runs of the shipped episode.
aura_add_test(test_e2e_twin SOURCES test_e2e_twin.cpp LIBRARIES aura_runtime aura_twin aura_eval)
if(TARGET test_e2e_twin AND TARGET aura_plugins)
  add_dependencies(test_e2e_twin aura_plugins)
endif()
