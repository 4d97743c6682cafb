# aura_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...])
#
# Builds an AURA plugin: a MODULE library named aura_<name>.so (no "lib" prefix), linked
# against Aura::sdk, with every symbol hidden except the entry point. The host finds a
# plugin named <name> as the file aura_<name>.so in its search path. In the AURA source
# tree the result lands in the build's plugin directory; out of tree it lands in the
# caller's binary directory (install it wherever AURA_PLUGIN_PATH points).
function(aura_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "aura_add_plugin(${name}): SOURCES is required")
  endif()
  set(target aura_plugin_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE Aura::sdk ${ARG_LIBRARIES})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME aura_${name}
    PREFIX ""
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(TARGET aura_plugins)
    add_dependencies(aura_plugins ${target})
  endif()
  if(DEFINED AURA_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AURA_PLUGIN_OUTPUT_DIR})
    install(TARGETS ${target} LIBRARY DESTINATION ${AURA_PLUGIN_INSTALL_DIR})
  endif()
endfunction()
