aura_add_bench(bench_world SOURCES bench_world.cpp LIBRARIES aura_world)
