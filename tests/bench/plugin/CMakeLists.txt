# Loading and configuring plugins: ten distinct plugin libraries (the fixture monitor
# built under ten names) into <build>/fixtures/bench_plugins.
if(NOT AURA_BUILD_BENCHMARKS)
  return()
endif()
set(bench_plugin_dir ${PROJECT_BINARY_DIR}/fixtures/bench_plugins)
aura_add_bench(bench_plugin SOURCES bench_plugin.cpp LIBRARIES aura_plugin)
target_compile_definitions(bench_plugin PRIVATE AURA_BENCH_PLUGIN_DIR="${bench_plugin_dir}")
foreach(i RANGE 0 9)
  set(target aura_bench_plugin_${i})
  add_library(${target} MODULE ${PROJECT_SOURCE_DIR}/tests/fixtures/plugins/monitor/fixture_monitor.c)
  target_link_libraries(${target} PRIVATE Aura::sdk)
  target_compile_definitions(${target} PRIVATE FIXTURE_NAME="bench_plugin_${i}")
  set_target_properties(${target} PROPERTIES OUTPUT_NAME aura_bench_plugin_${i} PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${bench_plugin_dir} C_VISIBILITY_PRESET hidden)
  add_dependencies(bench_plugin ${target})
endforeach()

# The added cost of process isolation per on_frame round trip (640x480).
aura_add_bench(bench_isolation SOURCES bench_isolation.cpp LIBRARIES aura_plugin)
add_dependencies(bench_isolation aura_fixture_plugins aura-plugin-runner)
