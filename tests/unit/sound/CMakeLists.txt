# The sound monitor's recognizer on speech espeak-ng synthesises at test time.
find_program(ESPEAK_NG espeak-ng)
if(TARGET aura_sound_core AND ESPEAK_NG)
  aura_add_test(test_sound SOURCES test_sound.cpp LIBRARIES aura_sound_core)
  if(TARGET test_sound)
    target_compile_definitions(test_sound PRIVATE AURA_ESPEAK_NG="${ESPEAK_NG}")
  endif()
endif()
