aura_add_bench(bench_action
  SOURCES bench_action.cpp
  LIBRARIES aura_action)
