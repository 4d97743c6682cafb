# Runs the built aura-eval on files the test writes and checks outputs and error messages.
aura_add_test(test_eval_cli SOURCES test_eval_cli.cpp LIBRARIES nlohmann_json::nlohmann_json)
if(TARGET test_eval_cli AND TARGET aura-eval)
  add_dependencies(test_eval_cli aura-eval)
  target_compile_definitions(test_eval_cli PRIVATE AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
endif()

# The export of a recording killed before its end (a workspace.mkv, no MP4) is refused with
# the way to make the MP4.
if(TARGET aura-eval)
  aura_add_cli_test(aura_eval_export_killed_recording RC 1
    EXPECT "has workspace.mkv but no workspace.mp4: a recording killed before its end"
           "ffmpeg -i workspace.mkv -c copy workspace.mp4"
    COMMAND aura-eval export lerobot ${PROJECT_SOURCE_DIR}/tests/fixtures/episodes/killed_recording
            ${CMAKE_CURRENT_BINARY_DIR}/killed_export)
endif()
