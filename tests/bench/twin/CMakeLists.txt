aura_add_bench(bench_twin SOURCES bench_twin.cpp LIBRARIES aura_twin)
