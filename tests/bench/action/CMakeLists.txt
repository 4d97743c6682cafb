aura_add_bench(bench_action
  SOURCES bench_action.cpp
  LIBRARIES aura_action)
aura_add_bench(bench_motion_check
  SOURCES bench_motion_check.cpp
  LIBRARIES aura_action)
