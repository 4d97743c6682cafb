aura_add_bench(bench_engine SOURCES bench_engine.cpp LIBRARIES aura_hybrid_bt_core aura_world)
# The goal planner: a decision on cuboid sorting with 4, 5, 8 and 16 cuboids, the search alone, the referee's proof.
aura_add_bench(bench_planner SOURCES bench_planner.cpp LIBRARIES aura_hybrid_bt_core aura_world)
