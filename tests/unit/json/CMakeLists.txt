aura_add_test(test_json SOURCES schema_test.cpp LIBRARIES aura_json)
