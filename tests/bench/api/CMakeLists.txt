aura_add_bench(bench_api SOURCES bench_api.cpp LIBRARIES aura_api)
if(TARGET bench_api)
  add_dependencies(bench_api aura_plugins)
endif()
