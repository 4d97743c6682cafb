# aura-host --record end to end, as separate processes: a recorded twin run replays through
# --source DIR and scores with aura-eval against its own interventions; SIGINT mid-recording
# leaves an episode both read; an unwritable folder and a full disk leave the run going.
if(NOT TARGET aura-host OR NOT TARGET aura-eval)
  return()
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
aura_add_test(test_record_host SOURCES test_record_host.cpp
              LIBRARIES nlohmann_json::nlohmann_json aura_opencv ${HDF5_C_LIBRARIES})
if(TARGET test_record_host)
  add_dependencies(test_record_host aura-host aura-eval aura_plugins)
  target_include_directories(test_record_host SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(test_record_host PRIVATE AURA_HOST_EXE="$<TARGET_FILE:aura-host>"
                             AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
  set_tests_properties(test_record_host PROPERTIES TIMEOUT 900)
endif()
