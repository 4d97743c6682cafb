# The voice's cost: espeak-ng synthesis of a question through the library (on the voice's
# worker, never the cycle) and say() as the cycle sees it (docs/performance.md).
if(TARGET aura_voice)
  aura_add_bench(bench_voice SOURCES bench_voice.cpp LIBRARIES aura_voice)
endif()
