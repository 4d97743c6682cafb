# MQTT evidence -> world model latency on loopback through a real Mosquitto broker.
find_program(AURA_MOSQUITTO_BENCH mosquitto PATHS /usr/sbin)
if(NOT AURA_MOSQUITTO_BENCH)
  return()
endif()
aura_add_bench(bench_mqtt SOURCES bench_mqtt.cpp LIBRARIES aura_mqtt aura_mqtt_monitor_core aura_host aura_world aura_task spdlog::spdlog)
if(TARGET bench_mqtt)
  target_include_directories(bench_mqtt PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
