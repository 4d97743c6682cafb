# aura-eval export lerobot end to end: the shipped twin episode, the same twice, and a fresh
# aura-host --record of the twin exported, then read back with hyparquet (npm, installed here
# by scripts/setup.sh; independent of the writer's parquet-wasm), ffprobe/ffmpeg and h5dump,
# and checked against the episodes' own files; missing files, npm packages and node are errors.
if(NOT TARGET aura-eval OR NOT TARGET aura-host)
  return()
endif()
find_program(AURA_NODE node)
if(NOT AURA_NODE)
  message(STATUS "lerobot export test: node not found; scripts/setup.sh installs nodejs")
  return()
endif()
add_test(NAME lerobot_export
         COMMAND ${AURA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_export.mjs $<TARGET_FILE:aura-eval>
                 $<TARGET_FILE:aura-host> ${PROJECT_SOURCE_DIR}/tasks/hand_layup ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(lerobot_export PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 LABELS e2e)
