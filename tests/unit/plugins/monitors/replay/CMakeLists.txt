aura_add_test(test_replay
  SOURCES test_replayer.cpp test_replay_plugin.cpp
  LIBRARIES aura_replay_core aura_plugin aura_task)
if(TARGET test_replay)
  add_dependencies(test_replay aura_plugin_replay)  # test_replay_plugin.cpp loads it
endif()
