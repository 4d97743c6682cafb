# The mqtt monitor: evidence from remote monitors over an MQTT broker (docs/distributed.md).
# aura_mqtt_monitor_core holds the message logic (clock offset and sync, age, config) so tests link it.
add_library(aura_mqtt_monitor_core STATIC src/remote_evidence.cpp src/clock_sync.cpp src/config.cpp)
target_include_directories(aura_mqtt_monitor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_mqtt_monitor_core PUBLIC aura_mqtt nlohmann_json::nlohmann_json)
set_target_properties(aura_mqtt_monitor_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(mqtt SOURCES src/plugin.cpp LIBRARIES aura_mqtt_monitor_core aura_plugin_support)
