aura_add_bench(bench_model SOURCES bench_model.cpp LIBRARIES aura_model aura_opencv)
