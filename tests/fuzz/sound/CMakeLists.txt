if(TARGET aura_sound_core)
  aura_add_fuzzer(fuzz_wav_decoder SOURCES fuzz_wav_decoder.cpp LIBRARIES aura_sound_core)
endif()
