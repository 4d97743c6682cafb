# aura_add_test(<name> SOURCES <src>... [LIBRARIES <lib>...])
#   A Catch2 (v2) test program registered with CTest under <name>. Tests get the
#   definitions AURA_SOURCE_DIR and AURA_BINARY_DIR to find fixtures and built plugins.
# aura_add_bench(<name> SOURCES <src>... [LIBRARIES <lib>...])
#   A Google Benchmark program; CTest runs it once, briefly, as a smoke test (label
#   "bench", failing on a benchmark's SkipWithError); real figures come from running it
#   by hand (docs/performance.md).
function(aura_add_test name)
  if(NOT AURA_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE aura_test_main ${ARG_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    AURA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AURA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
endfunction()

function(aura_add_bench name)
  if(NOT AURA_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark_main ${ARG_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    AURA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AURA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} --benchmark_min_time=0.001)
  # A benchmark that calls SkipWithError still exits 0; its "ERROR OCCURRED" fails the test.
  set_tests_properties(${name} PROPERTIES LABELS bench FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endfunction()

# aura_add_cli_test(<name> RC <code> [EXPECT <text>...] [MATCH <regex>...] [REFUSE <regex>...]
#                   COMMAND <program> <arg>...)
#   Runs a command (a target name is resolved to its file) and requires its exit code to be
#   <code>, its output to hold each EXPECT text, match each MATCH regex and no REFUSE regex
#   (AuraExpect.cmake; at most 9 of each). Use `cmake -E env` as <program> to set the environment.
function(aura_add_cli_test name)
  cmake_parse_arguments(ARG "" "RC" "EXPECT;MATCH;REFUSE;COMMAND" ${ARGN})
  if(NOT DEFINED ARG_RC OR NOT ARG_COMMAND)
    message(FATAL_ERROR "aura_add_cli_test(${name}): RC and COMMAND are required")
  endif()
  list(POP_FRONT ARG_COMMAND program)
  if(TARGET ${program})
    set(program $<TARGET_FILE:${program}>)
  endif()
  string(ASCII 31 separator)  # the unit separator: no argument holds it
  list(JOIN ARG_COMMAND "${separator}" args)
  set(defs)
  set(i 0)
  foreach(text IN LISTS ARG_EXPECT)
    math(EXPR i "${i} + 1")
    list(APPEND defs "-DEXPECT_${i}=${text}")
  endforeach()
  set(i 0)
  foreach(regex IN LISTS ARG_MATCH)
    math(EXPR i "${i} + 1")
    list(APPEND defs "-DMATCH_${i}=${regex}")
  endforeach()
  set(i 0)
  foreach(regex IN LISTS ARG_REFUSE)
    math(EXPR i "${i} + 1")
    list(APPEND defs "-DREFUSE_${i}=${regex}")
  endforeach()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DPROGRAM=${program}" "-DARGS=${args}" -DRC=${ARG_RC}
                                ${defs} -P ${PROJECT_SOURCE_DIR}/cmake/AuraExpect.cmake)
endfunction()

# aura_add_fuzzer(<name> SOURCES <src>... [LIBRARIES <lib>...])
#   A libFuzzer target (AURA_BUILD_FUZZERS=ON, clang). scripts/fuzz.sh runs each for a
#   bounded time on its seed corpus tests/fuzz/corpus/<name>.
function(aura_add_fuzzer name)
  if(NOT AURA_BUILD_FUZZERS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  if(NOT TARGET aura_fuzzers)
    add_custom_target(aura_fuzzers)
  endif()
  add_dependencies(aura_fuzzers ${name})
endfunction()
