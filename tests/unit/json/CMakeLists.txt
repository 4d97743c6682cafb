aura_add_test(test_json SOURCES parse_test.cpp schema_test.cpp structure_test.cpp text_file_test.cpp diagnostic_test.cpp pointer_test.cpp LIBRARIES aura_json)
