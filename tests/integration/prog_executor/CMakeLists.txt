# The prog skill executor loaded as a shared object through the real C ABI (prog_harness.hpp,
# shared by the three programs); the UR backend cases drive it against the local fake
# controller of tests/unit/action.
aura_add_test(test_prog_executor
  SOURCES test_prog_executor.cpp prog_harness.cpp ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_controller.cpp
          ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_wire.cpp
  LIBRARIES Aura::sdk aura_action nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_prog_executor)
  target_include_directories(test_prog_executor PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/action)
  add_dependencies(test_prog_executor aura_plugin_prog)
endif()

# Speed and separation monitoring through the plugin: the simulated arm and the fake controller.
aura_add_test(test_prog_separation
  SOURCES test_prog_separation.cpp prog_harness.cpp ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_controller.cpp
          ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_wire.cpp
  LIBRARIES Aura::sdk aura_action nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_prog_separation)
  target_include_directories(test_prog_separation PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/action)
  add_dependencies(test_prog_separation aura_plugin_prog)
endif()

# The live scene: objects the world model places, in the check and the planner at skill start.
aura_add_test(test_prog_live_scene SOURCES test_prog_live_scene.cpp prog_harness.cpp
  LIBRARIES Aura::sdk aura_action nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_prog_live_scene)
  add_dependencies(test_prog_live_scene aura_plugin_prog)
endif()

# Teleoperation runs: the twin on the test's clock, and the velocity stream to the fake controller.
aura_add_test(test_prog_teleop
  SOURCES test_prog_teleop.cpp prog_harness.cpp ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_controller.cpp
          ${PROJECT_SOURCE_DIR}/tests/unit/action/fake_ur_wire.cpp
  LIBRARIES Aura::sdk aura_action nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_prog_teleop)
  target_include_directories(test_prog_teleop PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/action)
  add_dependencies(test_prog_teleop aura_plugin_prog)
endif()
