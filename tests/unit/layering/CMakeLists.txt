# The core's layering (core/CMakeLists.txt's table, cmake/AuraLayering.cmake): the tree as it
# is passes, and a small tree that breaks every rule fails naming each break.
get_property(areas GLOBAL PROPERTY AURA_CORE_AREAS)
get_property(layers GLOBAL PROPERTY AURA_CORE_LAYERS)
string(REPLACE ";" "|" areas_arg "${areas}")
string(REPLACE ";" "|" layers_arg "${layers}")
add_test(NAME aura_layering
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DAREAS=${areas_arg} -DLAYERS=${layers_arg}
          -P ${PROJECT_SOURCE_DIR}/cmake/AuraLayering.cmake)
add_test(NAME aura_layering_rejects_violations
  COMMAND ${CMAKE_COMMAND} -DCHECK=${PROJECT_SOURCE_DIR}/cmake/AuraLayering.cmake
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/fixture -P ${CMAKE_CURRENT_SOURCE_DIR}/rejects_violations.cmake)
