# The core's layering check (DESIGN §2, docs/architecture.md "Layering").
#
# aura_check_layering(<root> <areas> <out_var>) reads the table of allowed dependencies
# (AURA_LAYER_<area>: the areas <area> may use directly; "sdk" allows the plugin SDK headers
# <aura/plugin.h> and <aura/plugin.hpp>) and sets <out_var> to one line per violation:
#   - the table itself: a dependency on an area that is not listed before it (the order of
#     <areas> is bottom to top, so every allowed arrow points down);
#   - an #include of aura/<area>/... in <root>/core/src/<a> or <root>/core/include/aura/<a>
#     that <a>'s row does not allow (an upward or undeclared area), of a plugin's header
#     (aura/<anything else>/...), or of an SDK header without "sdk";
#   - a target_link_libraries(aura_<a> ...) in <root>/core/src/<a>/CMakeLists.txt naming an
#     area library its row does not allow, or a plugin's library (aura_* that is neither an
#     area nor one of AURA_LAYER_EXTERNAL).
#   - an #include of an in-tree plugin's header (auraplug/...) anywhere in <root>/core:
#     areas, public headers and the apps;
#   - in the apps (<root>/core/apps, above every area), an #include of aura/<x>/... where
#     <x> is not an area.
#
# Run as a script: cmake -DROOT=<dir> -DAREAS=<a|b|...> -DLAYERS=<a=x,y|b=...> -P AuraLayering.cmake
# (lists joined by '|' so they survive a command line; exits non-zero, printing every
# violation).

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  cmake_minimum_required(VERSION 3.25)  # the project's policies (IN_LIST) when run with -P
endif()

set(AURA_LAYER_EXTERNAL aura_core aura_opencv aura_sdk)

# <out>: what <area> may name (itself and its row); <out>_text: its row for messages.
function(_aura_layering_allowed area out)
  set(${out} ${area} ${AURA_LAYER_${area}} PARENT_SCOPE)
  list(JOIN AURA_LAYER_${area} ", " text)
  if(text STREQUAL "")
    set(text "none")
  endif()
  set(${out}_text "${text}" PARENT_SCOPE)
endfunction()

function(_aura_layering_includes root area areas out)
  _aura_layering_allowed(${area} allowed)
  set(problems "")
  file(GLOB_RECURSE files LIST_DIRECTORIES false
       ${root}/core/src/${area}/*.cpp ${root}/core/src/${area}/*.hpp ${root}/core/src/${area}/*.h
       ${root}/core/include/aura/${area}/*.hpp ${root}/core/include/aura/${area}/*.h)
  list(SORT files)
  foreach(file IN LISTS files)
    file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]aura/")
    file(RELATIVE_PATH rel ${root} ${file})
    foreach(line IN LISTS lines)
      string(REGEX MATCH "[<\"]aura/([^>\"]+)[>\"]" _ "${line}")
      set(path ${CMAKE_MATCH_1})
      if(path MATCHES "^([A-Za-z0-9_]+)/")
        set(target ${CMAKE_MATCH_1})
        if(target IN_LIST areas)
          if(NOT target IN_LIST allowed)
            list(APPEND problems "${rel}: includes aura/${path}: area ${area} may not use area ${target} (allowed: ${allowed_text})")
          endif()
        else()
          list(APPEND problems "${rel}: includes aura/${path}: a plugin's header (the core never includes a plugin)")
        endif()
      elseif(path STREQUAL "plugin.h" OR path STREQUAL "plugin.hpp")
        if(NOT "sdk" IN_LIST allowed)
          list(APPEND problems "${rel}: includes aura/${path}: area ${area} may not use the plugin ABI (sdk)")
        endif()
      else()
        list(APPEND problems "${rel}: includes aura/${path}: not a core area's header")
      endif()
    endforeach()
  endforeach()
  set(${out} ${problems} PARENT_SCOPE)
endfunction()

function(_aura_layering_links root area areas out)
  _aura_layering_allowed(${area} allowed)
  set(problems "")
  set(file ${root}/core/src/${area}/CMakeLists.txt)
  if(EXISTS ${file})
    file(READ ${file} text)
    string(REGEX MATCHALL "target_link_libraries\\([ \t\r\n]*aura_${area}[ \t\r\n][^)]*\\)" calls "${text}")
    foreach(call IN LISTS calls)
      string(REGEX MATCHALL "aura_[A-Za-z0-9_]+" names "${call}")
      list(REMOVE_DUPLICATES names)
      foreach(name IN LISTS names)
        string(REGEX REPLACE "^aura_" "" target ${name})
        if(name STREQUAL "aura_${area}" OR name IN_LIST AURA_LAYER_EXTERNAL)
          continue()
        endif()
        if(target IN_LIST areas)
          if(NOT target IN_LIST allowed)
            list(APPEND problems "core/src/${area}/CMakeLists.txt: aura_${area} links ${name}: area ${area} may not use area ${target} (allowed: ${allowed_text})")
          endif()
        else()
          list(APPEND problems "core/src/${area}/CMakeLists.txt: aura_${area} links ${name}: a plugin's library (the core never links a plugin)")
        endif()
      endforeach()
    endforeach()
  endif()
  set(${out} ${problems} PARENT_SCOPE)
endfunction()

# auraplug/... anywhere under core/ (areas, headers, apps); aura/<not an area>/... in the apps.
function(_aura_layering_plugin_headers root areas out)
  set(problems "")
  file(GLOB_RECURSE files LIST_DIRECTORIES false
       ${root}/core/*.cpp ${root}/core/*.hpp ${root}/core/*.h)
  list(SORT files)
  foreach(file IN LISTS files)
    file(RELATIVE_PATH rel ${root} ${file})
    file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]aura(plug)?/")
    foreach(line IN LISTS lines)
      string(REGEX MATCH "[<\"](aura(plug)?)/([^>\"]+)[>\"]" _ "${line}")
      set(prefix ${CMAKE_MATCH_1})
      set(path ${CMAKE_MATCH_3})
      if(prefix STREQUAL "auraplug")
        list(APPEND problems "${rel}: includes auraplug/${path}: a plugin's header (the core never includes a plugin)")
      elseif(rel MATCHES "^core/apps/" AND path MATCHES "^([A-Za-z0-9_]+)/" AND NOT CMAKE_MATCH_1 IN_LIST areas)
        list(APPEND problems "${rel}: includes aura/${path}: a plugin's header (the core never includes a plugin)")
      endif()
    endforeach()
  endforeach()
  set(${out} ${problems} PARENT_SCOPE)
endfunction()

function(aura_check_layering root areas out)
  _aura_layering_plugin_headers(${root} "${areas}" problems)
  set(below "")
  foreach(area IN LISTS areas)
    foreach(dep IN LISTS AURA_LAYER_${area})
      if(NOT dep STREQUAL "sdk" AND NOT dep IN_LIST below)
        list(APPEND problems "the layer table: ${area} -> ${dep} does not point down (${dep} is not listed before ${area})")
      endif()
    endforeach()
    _aura_layering_includes(${root} ${area} "${areas}" includes)
    _aura_layering_links(${root} ${area} "${areas}" links)
    list(APPEND problems ${includes} ${links})
    list(APPEND below ${area})
  endforeach()
  set(${out} ${problems} PARENT_SCOPE)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  if(NOT ROOT OR NOT AREAS)
    message(FATAL_ERROR "usage: cmake -DROOT=<dir> -DAREAS=<a|b> -DLAYERS=<a=x,y|b=> -P AuraLayering.cmake")
  endif()
  string(REPLACE "|" ";" AREAS "${AREAS}")
  string(REPLACE "|" ";" LAYERS "${LAYERS}")
  foreach(row IN LISTS LAYERS)
    string(REGEX MATCH "^([^=]+)=(.*)$" _ "${row}")
    string(REPLACE "," ";" deps "${CMAKE_MATCH_2}")
    set(AURA_LAYER_${CMAKE_MATCH_1} ${deps})
  endforeach()
  aura_check_layering(${ROOT} "${AREAS}" problems)
  if(problems)
    list(LENGTH problems count)
    list(JOIN problems "\n  " text)
    message(FATAL_ERROR "layering: ${count} violation(s):\n  ${text}")
  endif()
  message(STATUS "layering: ok")
endif()
