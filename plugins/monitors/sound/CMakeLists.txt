# The sound monitor (paper §3.3.4): speech to utterance events with PocketSphinx, its JSGF
# grammar generated from the task's skill catalog and object names. Built only when
# PocketSphinx is installed (scripts/setup.sh: libpocketsphinx-dev, pocketsphinx-en-us).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(POCKETSPHINX pocketsphinx sphinxbase)
endif()
if(NOT POCKETSPHINX_FOUND)
  message(STATUS "sound monitor: PocketSphinx not found, not built")
  return()
endif()
add_library(aura_sound_core STATIC src/speech.cpp)
target_include_directories(aura_sound_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Debian's .pc files name include folders that do not exist (/usr/include/sphinxbase).
set(_sphinx_includes)
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(IS_DIRECTORY ${dir})
    list(APPEND _sphinx_includes ${dir})
  endif()
endforeach()
target_include_directories(aura_sound_core SYSTEM PRIVATE ${_sphinx_includes})
target_link_libraries(aura_sound_core PUBLIC aura_task nlohmann_json::nlohmann_json PRIVATE ${POCKETSPHINX_LIBRARIES})
target_compile_definitions(aura_sound_core PRIVATE AURA_SPHINX_MODEL_DIR="/usr/share/pocketsphinx/model/en-us")
set_target_properties(aura_sound_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

aura_add_plugin(sound SOURCES src/plugin.cpp LIBRARIES aura_sound_core)
