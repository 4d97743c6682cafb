# The sound monitor's interpreter and endpointer (always), and its recognizer and
# microphone capture on speech espeak-ng synthesises at test time.
aura_add_test(test_sound_text SOURCES test_sound_text.cpp LIBRARIES aura_sound_text)
find_program(ESPEAK_NG espeak-ng)
if(TARGET aura_sound_core AND ESPEAK_NG)
  aura_add_test(test_sound SOURCES test_sound.cpp LIBRARIES aura_sound_core)
  if(TARGET test_sound)
    target_compile_definitions(test_sound PRIVATE AURA_ESPEAK_NG="${ESPEAK_NG}")
  endif()
endif()

# The plugin with the audio_llm recognizer, against the model area's local server.
if(TARGET aura_plugin_sound AND TARGET aura_test_openai_server AND ESPEAK_NG)
  aura_add_test(test_sound_audio_llm SOURCES test_sound_audio_llm.cpp
    LIBRARIES aura_plugin aura_task aura_sound_core aura_test_openai_server)
  if(TARGET test_sound_audio_llm)
    add_dependencies(test_sound_audio_llm aura_plugin_sound)
    target_compile_definitions(test_sound_audio_llm PRIVATE AURA_ESPEAK_NG="${ESPEAK_NG}")
  endif()
endif()

# Echo suppression: the robot's voice (aura_voice) into the plugin's speech path.
if(TARGET aura_plugin_sound AND TARGET aura_voice)
  aura_add_test(test_sound_echo SOURCES test_sound_echo.cpp LIBRARIES aura_plugin aura_task aura_voice)
  if(TARGET test_sound_echo)
    add_dependencies(test_sound_echo aura_plugin_sound)
  endif()
endif()
