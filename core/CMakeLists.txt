# libaura_core: one static library per area (core/src/<area>), all of them reachable
# through the umbrella target aura_core. Public headers live in core/include/aura/<area>.
add_library(aura_core INTERFACE)
add_library(Aura::core ALIAS aura_core)

# The areas, bottom to top, and the one table of what each may use directly (its #includes
# and its target_link_libraries): every arrow points down, to an area listed before it.
# "sdk" is the plugin ABI (<aura/plugin.h>, <aura/plugin.hpp>), kept at the plugin area's
# boundary. docs/architecture.md draws this table; cmake/AuraLayering.cmake checks it at
# configure time and in the test aura_layering.
set(AURA_CORE_AREAS json mqtt decision source voice task action teleop model eval export world plugin twin runtime record api host site)
set(AURA_LAYER_json "")
set(AURA_LAYER_mqtt "")
set(AURA_LAYER_decision "")
set(AURA_LAYER_source "")
set(AURA_LAYER_voice "")
set(AURA_LAYER_task json)
set(AURA_LAYER_action json)
set(AURA_LAYER_teleop "")
set(AURA_LAYER_model json)
set(AURA_LAYER_eval decision json)
set(AURA_LAYER_export "")
set(AURA_LAYER_world task)
set(AURA_LAYER_plugin model task json sdk)
set(AURA_LAYER_twin source task action json)
set(AURA_LAYER_runtime decision plugin source voice world task json)
set(AURA_LAYER_record runtime source action)
set(AURA_LAYER_api runtime source eval world task json)
set(AURA_LAYER_host api runtime record twin plugin model eval action teleop source task json mqtt)
set(AURA_LAYER_site api mqtt)

include(${PROJECT_SOURCE_DIR}/cmake/AuraLayering.cmake)
aura_check_layering(${PROJECT_SOURCE_DIR} "${AURA_CORE_AREAS}" layering_problems)
if(layering_problems)
  list(JOIN layering_problems "\n  " layering_text)
  message(FATAL_ERROR "core layering (core/CMakeLists.txt, docs/architecture.md):\n  ${layering_text}")
endif()
# The table for the layering test (tests/unit/layering), as -DLAYERS rows "area=dep,dep".
set(layering_rows "")
foreach(area IN LISTS AURA_CORE_AREAS)
  list(JOIN AURA_LAYER_${area} "," deps)
  list(APPEND layering_rows "${area}=${deps}")
endforeach()
set_property(GLOBAL PROPERTY AURA_CORE_AREAS "${AURA_CORE_AREAS}")
set_property(GLOBAL PROPERTY AURA_CORE_LAYERS "${layering_rows}")

foreach(area IN LISTS AURA_CORE_AREAS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    add_subdirectory(src/${area})
  endif()
endforeach()

add_subdirectory(apps)
