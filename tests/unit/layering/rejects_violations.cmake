# cmake -DCHECK=<AuraLayering.cmake> -DWORK=<scratch dir> -P rejects_violations.cmake
#
# Builds two small trees with the areas "low" and "high" (high may use low): a clean one,
# which must pass, and one that breaks each rule once, which must fail naming every break.
cmake_minimum_required(VERSION 3.25)
function(write_tree root)
  file(REMOVE_RECURSE ${root})
  file(WRITE ${root}/core/include/aura/low/low.hpp "#pragma once\n#include <vector>\n")
  file(WRITE ${root}/core/src/low/low.cpp "#include \"aura/low/low.hpp\"\n")
  file(WRITE ${root}/core/src/low/CMakeLists.txt
       "add_library(aura_low STATIC low.cpp)\ntarget_link_libraries(aura_low PUBLIC aura_opencv)\n")
  file(WRITE ${root}/core/include/aura/high/high.hpp "#pragma once\n#include \"aura/low/low.hpp\"\n")
  file(WRITE ${root}/core/src/high/high.cpp "#include \"aura/high/high.hpp\"\n")
  file(WRITE ${root}/core/src/high/CMakeLists.txt
       "add_library(aura_high STATIC high.cpp)\ntarget_link_libraries(aura_high\n  PUBLIC aura_low)\n")
  file(WRITE ${root}/core/apps/tool.cpp "#include \"aura/high/high.hpp\"\n#include <aura/plugin.h>\n")
endfunction()

function(run_check root layers out_rc out_text)
  execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${root} -DAREAS=low|high "-DLAYERS=${layers}" -P ${CHECK}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_text} "${stdout}${stderr}" PARENT_SCOPE)
endfunction()

set(clean ${WORK}/clean)
write_tree(${clean})
run_check(${clean} "low=|high=low" rc text)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the clean tree failed the layering check:\n${text}")
endif()

set(broken ${WORK}/broken)
write_tree(${broken})
# An upward include, a plugin's header (under either prefix, in an area or in an app), the
# plugin ABI outside "sdk", an upward link, a plugin's library, and a table row that points up.
file(APPEND ${broken}/core/src/low/low.cpp "#include \"aura/high/high.hpp\"\n")
file(APPEND ${broken}/core/include/aura/high/high.hpp
     "#include <auraplug/hybrid_bt/tree.hpp>\n#include <aura/hybrid_bt/tree.hpp>\n#include <aura/plugin.h>\n")
file(APPEND ${broken}/core/apps/tool.cpp "#include \"auraplug/gesture/gesture_monitor.hpp\"\n#include <aura/gesture/x.hpp>\n")
file(WRITE ${broken}/core/src/low/CMakeLists.txt
     "add_library(aura_low STATIC low.cpp)\ntarget_link_libraries(aura_low PUBLIC aura_high)\n")
file(WRITE ${broken}/core/src/high/CMakeLists.txt
     "add_library(aura_high STATIC high.cpp)\ntarget_link_libraries(aura_high PUBLIC aura_low\n  PRIVATE aura_hybrid_bt_core)\n")
run_check(${broken} "low=|high=low" rc text)
if(rc EQUAL 0)
  message(FATAL_ERROR "the broken tree passed the layering check:\n${text}")
endif()
foreach(expected
    "core/src/low/low.cpp: includes aura/high/high.hpp: area low may not use area high"
    "core/include/aura/high/high.hpp: includes auraplug/hybrid_bt/tree.hpp: a plugin's header"
    "core/include/aura/high/high.hpp: includes aura/hybrid_bt/tree.hpp: a plugin's header"
    "core/apps/tool.cpp: includes auraplug/gesture/gesture_monitor.hpp: a plugin's header"
    "core/apps/tool.cpp: includes aura/gesture/x.hpp: a plugin's header"
    "core/include/aura/high/high.hpp: includes aura/plugin.h: area high may not use the plugin ABI (sdk)"
    "core/src/low/CMakeLists.txt: aura_low links aura_high: area low may not use area high"
    "core/src/high/CMakeLists.txt: aura_high links aura_hybrid_bt_core: a plugin's library"
    "layering: 8 violation(s)")
  string(FIND "${text}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the layering check did not say \"${expected}\":\n${text}")
  endif()
endforeach()

# A table whose arrow points up is refused even when the tree obeys it.
run_check(${clean} "low=high|high=low" rc text)
string(FIND "${text}" "the layer table: low -> high does not point down" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "an upward table row was not refused:\n${text}")
endif()
message(STATUS "layering check: the clean tree passes, every break is named")
