# libFuzzer target of the json area: parse_text with small limits.
aura_add_fuzzer(fuzz_json_structure SOURCES fuzz_json_structure.cpp LIBRARIES aura_json)
# aura::json::Schema: compile and validate [schema, instance] pairs (seeds from the JSON
# Schema Test Suite's supported keywords).
aura_add_fuzzer(fuzz_json_schema SOURCES fuzz_json_schema.cpp LIBRARIES aura_json)
