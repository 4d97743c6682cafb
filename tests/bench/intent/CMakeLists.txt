aura_add_bench(bench_intent SOURCES bench_intent.cpp LIBRARIES aura_intent_core aura_replay_core aura_task)
aura_add_bench(bench_observed_progress SOURCES bench_observed_progress.cpp
               LIBRARIES aura_observed_progress_core aura_task)
