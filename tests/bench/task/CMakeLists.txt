aura_add_bench(bench_task SOURCES bench_task.cpp LIBRARIES aura_task)
