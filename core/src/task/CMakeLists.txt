# aura_task: task configuration (paper §3.7) -- loading, schema validation, cross-file
# checks, the expression language, summaries and DOT output. The JSON Schemas in schemas/
# are published as files (docs/configuration.md) and embedded into the library here.
set(AURA_TASK_SCHEMAS task_dag task_profile state_schema robot_skills initial_scene named_positions)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/generated/schemas_embedded.hpp)
set(_content "// Generated from core/src/task/schemas/*.schema.json by core/src/task/CMakeLists.txt.\n#pragma once\n")
foreach(schema IN LISTS AURA_TASK_SCHEMAS)
  set(_file ${CMAKE_CURRENT_SOURCE_DIR}/schemas/${schema}.schema.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
  file(READ ${_file} _text)
  string(REPLACE "_" ";" _parts ${schema})
  set(_name "")
  foreach(part IN LISTS _parts)
    string(SUBSTRING ${part} 0 1 _first)
    string(TOUPPER ${_first} _first)
    string(SUBSTRING ${part} 1 -1 _rest)
    string(APPEND _name ${_first}${_rest})
  endforeach()
  string(APPEND _content "inline constexpr const char* k${_name}Schema = R\"aura_schema(${_text})aura_schema\";\n")
endforeach()
file(CONFIGURE OUTPUT ${_embedded} CONTENT "${_content}" @ONLY)

add_library(aura_task STATIC
  documents.cpp
  expression.cpp
  expression_lexer.cpp
  load_dag.cpp
  load_profile.cpp
  load_scene.cpp
  load_skills.cpp
  load_state.cpp
  loader.cpp
  loader_support.cpp
  overrides.cpp
  owners.cpp
  report.cpp
  schemas.cpp
  skill_gates.cpp
  skill_resolver.cpp
  snapshot_view.cpp
  task.cpp
  value.cpp
  workflow_config.cpp)
target_include_directories(aura_task PUBLIC ${PROJECT_SOURCE_DIR}/core/include
                                     PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(aura_task PUBLIC aura_json nlohmann_json::nlohmann_json
                                PRIVATE yaml-cpp)
target_link_libraries(aura_core INTERFACE aura_task)
