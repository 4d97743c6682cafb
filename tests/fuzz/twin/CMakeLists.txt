# libFuzzer target of the twin area: the performer script (twin.json) against the shipped task.
aura_add_fuzzer(fuzz_twin_script SOURCES fuzz_twin_script.cpp LIBRARIES aura_twin)
if(TARGET fuzz_twin_script)
  target_compile_definitions(fuzz_twin_script PRIVATE AURA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
