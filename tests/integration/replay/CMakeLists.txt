# The replay monitor through aura-host on a generated hand_layup episode, scored by
# aura-eval intent (issue #9's self-check).
aura_add_test(test_replay_host SOURCES test_replay_host.cpp LIBRARIES nlohmann_json::nlohmann_json aura_opencv)
if(TARGET test_replay_host AND TARGET aura-host AND TARGET aura-eval)
  add_dependencies(test_replay_host aura-host aura-eval aura_plugin_replay aura_plugin_perception
                   aura_plugin_hybrid_bt aura_plugin_prog)
  target_compile_definitions(test_replay_host PRIVATE
    AURA_HOST_EXE="$<TARGET_FILE:aura-host>" AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
endif()
