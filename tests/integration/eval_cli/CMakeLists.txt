# Runs the built aura-eval on files the test writes and checks outputs and error messages.
aura_add_test(test_eval_cli SOURCES test_eval_cli.cpp LIBRARIES nlohmann_json::nlohmann_json)
if(TARGET test_eval_cli AND TARGET aura-eval)
  add_dependencies(test_eval_cli aura-eval)
  target_compile_definitions(test_eval_cli PRIVATE AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
endif()
