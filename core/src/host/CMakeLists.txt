# aura_host: the composition root the apps link -- aura-host's commands (run, --check,
# --list-plugins), the default-run policy, the model service's wiring, scoring and plots
# after a run, the task summary and DAG rendering, and the source kinds it registers.
add_library(aura_host STATIC
  console.cpp
  host_commands.cpp
  host_run.cpp
  mqtt_commands.cpp
  mqtt_publisher.cpp
  record_run.cpp
  spacemouse_bridge.cpp
  study_run.cpp
  task_check.cpp
  task_motions.cpp
  task_report.cpp)
target_include_directories(aura_host PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_host
  PUBLIC aura_runtime aura_plugin aura_task aura_json aura_mqtt aura_api aura_teleop
  PRIVATE aura_record aura_twin aura_source aura_action aura_model aura_eval
          nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
target_compile_definitions(aura_host PRIVATE AURA_VERSION="${PROJECT_VERSION}")
target_link_libraries(aura_core INTERFACE aura_host)
