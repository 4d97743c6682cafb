# aura_json: diagnostics and JSON Schema validation shared by every loader.
add_library(aura_json STATIC diagnostic.cpp parse.cpp pointer.cpp schema.cpp schema_compile.cpp schema_text.cpp
                              schema_validate.cpp structure.cpp text_file.cpp)
target_include_directories(aura_json PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_json PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(aura_core INTERFACE aura_json)
