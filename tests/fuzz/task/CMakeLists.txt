# libFuzzer targets of the task area: the whole loader (one file of a real task replaced by
# the input) and the expression language alone.
aura_add_fuzzer(fuzz_task_loader SOURCES fuzz_task_loader.cpp LIBRARIES aura_task)
if(TARGET fuzz_task_loader)
  target_compile_definitions(fuzz_task_loader PRIVATE AURA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
aura_add_fuzzer(fuzz_task_expression SOURCES fuzz_task_expression.cpp LIBRARIES aura_task)
