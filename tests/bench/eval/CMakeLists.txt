aura_add_bench(bench_eval SOURCES bench_eval.cpp LIBRARIES aura_eval)
