if(TARGET aura_mqtt_monitor_core AND TARGET aura_site)
  aura_add_fuzzer(fuzz_mqtt_messages SOURCES fuzz_mqtt_messages.cpp LIBRARIES aura_mqtt_monitor_core aura_site)
endif()
