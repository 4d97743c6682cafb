# Study files (aura/eval/study.hpp): the loader's errors, and the shipped studies/paper.json
# run by the real aura-eval, its tables and plot compared with docs/evaluation.md.
aura_add_test(test_study SOURCES test_study.cpp LIBRARIES aura_eval aura_opencv nlohmann_json::nlohmann_json)
if(TARGET test_study AND TARGET aura-eval)
  add_dependencies(test_study aura-eval)
  target_compile_definitions(test_study PRIVATE AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
  # 72 offline runs: about 2 minutes on two idle cores, far more under a sanitizer, so it is
  # an e2e test (the asan preset leaves those out; the host runs they make are the default
  # runs' code, which the sanitizer build covers elsewhere).
  set_tests_properties(test_study PROPERTIES TIMEOUT 1200 LABELS e2e)
endif()
