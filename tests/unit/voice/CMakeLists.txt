# The robot's voice on the real espeak-ng library and the real ALSA library (a test-local
# `type file` PCM records what is played).
if(TARGET aura_voice)
  aura_add_test(test_voice SOURCES test_voice.cpp LIBRARIES aura_voice)
endif()
