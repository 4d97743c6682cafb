# Conformance of aura::json::Schema against the official JSON Schema Test Suite (Debian
# json-schema-test-suite, installed by scripts/setup.sh) and a compile check of every
# shipped schema. The suite's directory can be overridden for a suite installed elsewhere.
set(AURA_JSON_SCHEMA_SUITE_DIR /usr/share/json-schema-test-suite/tests/draft7
    CACHE PATH "draft-7 directory of the JSON Schema Test Suite")
aura_add_test(test_json_schema_suite SOURCES suite_test.cpp LIBRARIES aura_json)
if(TARGET test_json_schema_suite)
  target_compile_definitions(test_json_schema_suite PRIVATE AURA_JSON_SCHEMA_SUITE_DIR="${AURA_JSON_SCHEMA_SUITE_DIR}")
endif()

if(TARGET aura_hybrid_bt_core AND TARGET aura_twin)
  aura_add_test(test_json_schema_shipped SOURCES shipped_test.cpp
    LIBRARIES aura_json aura_task aura_twin aura_plugin aura_hybrid_bt_core)
  if(TARGET test_json_schema_shipped)
    add_dependencies(test_json_schema_shipped aura_plugins)
  endif()
endif()
