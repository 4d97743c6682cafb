# The wall time of a study (aura-eval study): one offline run of a shipped episode through
# the host's run_task, and (AURA_BENCH_PAPER_STUDY=1) the whole studies/paper.json.
aura_add_bench(bench_study SOURCES bench_study.cpp LIBRARIES aura_host aura_eval aura_twin aura_task)
if(TARGET bench_study AND TARGET aura_plugins)
  add_dependencies(bench_study aura_plugins)
endif()
