# The monitors of issue #13 through aura-host on hand_layup's shipped twin episode, with
# hand landmark and body keypoint events the test synthesises.
aura_add_test(test_monitors_host SOURCES test_monitors_host.cpp LIBRARIES aura_pose_core)
if(TARGET test_monitors_host AND TARGET aura-host)
  add_dependencies(test_monitors_host aura-host aura_plugin_gesture aura_plugin_activity aura_plugin_performance aura_plugin_perception aura_plugin_replay aura_plugin_hybrid_bt aura_plugin_prog)
  target_include_directories(test_monitors_host PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(test_monitors_host PRIVATE AURA_HOST_EXE="$<TARGET_FILE:aura-host>")
endif()
if(TARGET test_monitors_host AND TARGET aura_plugin_sound)
  find_program(ESPEAK_NG espeak-ng)
  if(ESPEAK_NG)
    add_dependencies(test_monitors_host aura_plugin_sound)
    target_compile_definitions(test_monitors_host PRIVATE AURA_ESPEAK_NG="${ESPEAK_NG}")
    # read_wav_16k for the microphone case, and AURA_SOUND_ALSA when the plugin has ALSA.
    target_link_libraries(test_monitors_host PRIVATE aura_sound_core)
  endif()
endif()
