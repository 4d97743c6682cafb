# The "prog" skill executor: runs a skill's .prog program on the configured robot backend.
aura_add_plugin(prog
  SOURCES prog_executor.cpp config.cpp maintenance.cpp robot_json.cpp separation_guard.cpp live_motion.cpp position_store.cpp skill_program.cpp teleop_session.cpp robot_events.cpp
  LIBRARIES aura_action aura_task aura_json nlohmann_json::nlohmann_json Threads::Threads)
