# aura_precompile_headers(): once every target exists, gives each C++ target of the project
# with two or more C++ sources a precompiled <nlohmann/json.hpp>. Parsing that header is
# most of the cost of a translation unit here (about 3.5 s of CPU per file, measured with
# gcc -O3 and clang -O1 + ASan), so a cold build -- what CI does -- is much shorter.
# Each target compiles its own PCH with its own flags, so it is always valid (no flag
# matching across targets); one-source targets would pay more for the PCH than they save.
# Skipped: libFuzzer targets (fuzz_*) and examples/ (third-party style code must build
# with its own includes only). Off by default; the clang "asan" preset (CI's second full
# build) turns it on. With gcc 12 at -O3 it is left off: code from a precompiled libstdc++
# loses its system-header status there and -Warray-bounds / -Wstringop-overread false
# positives inside char_traits.h fail a -Werror build.
option(AURA_PCH "Precompile nlohmann/json.hpp for the project's multi-source C++ targets" OFF)

function(_aura_targets_below dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _aura_targets_below(${sub} below)
    list(APPEND targets ${below})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(aura_precompile_headers)
  if(NOT AURA_PCH)
    return()
  endif()
  _aura_targets_below(${PROJECT_SOURCE_DIR} targets)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      continue()
    endif()
    get_target_property(source_dir ${target} SOURCE_DIR)
    if(target MATCHES "^fuzz_" OR source_dir MATCHES "/examples(/|$)")
      continue()
    endif()
    get_target_property(sources ${target} SOURCES)
    list(FILTER sources INCLUDE REGEX "\\.cpp$")
    list(LENGTH sources count)
    if(count GREATER_EQUAL 2)
      target_precompile_headers(${target} PRIVATE "$<$<COMPILE_LANGUAGE:CXX>:<nlohmann/json.hpp>>")
      if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        # Without it clang stamps the .pch with the mtimes of its inputs (cmake_pch.hxx is
        # written anew in every build tree), so no two PCHs are alike and ccache, which
        # hashes the PCH into every translation unit that uses it, never hits. (A checkout
        # at another path still misses: CMake names the PCH by absolute path behind -Xclang,
        # which ccache's base_dir does not rewrite; CI's fresh clones at one path do hit.)
        target_compile_options(${target} PRIVATE "$<$<COMPILE_LANGUAGE:CXX>:SHELL:-Xclang -fno-pch-timestamp>")
      endif()
    endif()
  endforeach()
endfunction()
