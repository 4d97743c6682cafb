# libaura_core: one static library per area (core/src/<area>), all of them reachable
# through the umbrella target aura_core. Public headers live in core/include/aura/<area>.
add_library(aura_core INTERFACE)
add_library(Aura::core ALIAS aura_core)

# The areas, in dependency order. Each area's CMakeLists defines aura_<area> and adds it
# to aura_core.
set(AURA_CORE_AREAS json decision task world plugin runtime action model eval twin api)
foreach(area IN LISTS AURA_CORE_AREAS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    add_subdirectory(src/${area})
  endif()
endforeach()

add_subdirectory(apps)
