# Teleoperation (docs/teleop.md) over real sockets on a real live run of tasks/hand_layup.
aura_add_test(test_teleop_api SOURCES test_teleop_api.cpp LIBRARIES aura_api)
if(TARGET test_teleop_api)
  add_dependencies(test_teleop_api aura_plugins)
  set_tests_properties(test_teleop_api PROPERTIES TIMEOUT 180)
endif()

# A recorded SpaceMouse session: aura-host on the twin, the real libspnav from a fake
# spacenavd, then the episode replayed and scored against its labels.
if(TARGET aura-host AND TARGET aura-eval)
  find_package(HDF5 REQUIRED COMPONENTS C)
  aura_add_test(test_teleop_session SOURCES test_teleop_session.cpp LIBRARIES aura_api ${HDF5_C_LIBRARIES})
  if(TARGET test_teleop_session)
    add_dependencies(test_teleop_session aura-host aura-eval aura_plugins)
    target_include_directories(test_teleop_session SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
    target_compile_definitions(test_teleop_session PRIVATE AURA_HOST_EXE="$<TARGET_FILE:aura-host>"
                               AURA_EVAL_EXE="$<TARGET_FILE:aura-eval>")
    set_tests_properties(test_teleop_session PROPERTIES TIMEOUT 400)
  endif()
endif()
