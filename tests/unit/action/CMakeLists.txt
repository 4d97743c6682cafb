aura_add_test(test_action
  SOURCES test_arm_model.cpp test_check.cpp test_kinematics.cpp test_named_positions.cpp test_program.cpp test_sim_robot.cpp test_interpreter.cpp
          test_urscript.cpp test_rtde.cpp test_separation.cpp test_motion_bounds.cpp test_teleop_control.cpp
  LIBRARIES aura_action)

# The UR controller backend against a local fake controller (real sockets, real framing).
aura_add_test(test_ur_backend
  SOURCES fake_ur_controller.cpp fake_ur_wire.cpp test_ur_backend.cpp test_ur_motion_timeout.cpp
  LIBRARIES aura_action)
# The heartbeat watchdog: a host process killed mid-motion, the arm stopped by the controller.
aura_add_test(test_ur_heartbeat
  SOURCES fake_ur_controller.cpp fake_ur_wire.cpp test_ur_heartbeat.cpp
  LIBRARIES aura_action)
aura_add_test(test_ur_programs
  SOURCES fake_ur_controller.cpp fake_ur_wire.cpp test_ur_programs.cpp
  LIBRARIES aura_action nlohmann_json::nlohmann_json)

# The fake controller as a process of its own (tests/e2e/dashboard runs aura-host against it).
if(AURA_BUILD_TESTS)
  add_executable(fake_ur_controller fake_ur_controller_main.cpp fake_ur_controller.cpp fake_ur_wire.cpp)
  target_link_libraries(fake_ur_controller PRIVATE aura_action)
endif()

# Collision checking with FCL (core/src/action/collision.cpp).
aura_add_test(test_collision
  SOURCES test_collision.cpp test_motion_check.cpp test_live_scene.cpp
  LIBRARIES aura_action)

# OMPL planning around FCL-checked obstacles, movej's plan= and planned paths in the interpreter.
aura_add_test(test_motion_plan
  SOURCES test_motion_plan.cpp
  LIBRARIES aura_action)
