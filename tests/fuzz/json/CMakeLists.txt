# libFuzzer target of the json area: parse_text with small limits.
aura_add_fuzzer(fuzz_json_structure SOURCES fuzz_json_structure.cpp LIBRARIES aura_json)
