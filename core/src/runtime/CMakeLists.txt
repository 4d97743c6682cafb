# aura_runtime: the sense-decide-act cycle, its clocks and outputs. It opens its source
# through aura_source's registry and knows no source kind, plugin or command line.
add_library(aura_runtime STATIC
  cycle_watchdog.cpp
  conversation.cpp
  decision_pipeline.cpp
  dialogue.cpp
  robot_voice.cpp
  emergency_stop.cpp
  manual_gates.cpp
  monitor_runner.cpp
  monitor_scheduler.cpp
  operator_commands.cpp
  robot_control.cpp
  teleop_control.cpp
  robot_recovery.cpp
  run_outputs.cpp
  run_report.cpp
  runtime.cpp
  runtime_services.cpp
  safety_guard.cpp
  skill_dispatcher.cpp
  skill_ledger.cpp
  interruption.cpp
  isolation_watch.cpp)
target_include_directories(aura_runtime PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_runtime PUBLIC aura_decision aura_plugin aura_source aura_task aura_world aura_json aura_opencv
  nlohmann_json::nlohmann_json spdlog::spdlog Boost::headers Threads::Threads)
if(TARGET aura_voice)
  target_link_libraries(aura_runtime PUBLIC aura_voice)
endif()
target_link_libraries(aura_core INTERFACE aura_runtime)
