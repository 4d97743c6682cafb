aura_add_bench(bench_action
  SOURCES bench_action.cpp bench_separation.cpp
  LIBRARIES aura_action)
