# The recorder's cost: a frame pair (two 640x480 cameras) on the cycle thread and through the
# encoders, and joint states at 500 Hz into signals.h5 (docs/performance.md).
aura_add_bench(bench_record SOURCES bench_record.cpp LIBRARIES aura_record)
