# The sound monitor (paper §3.3.4): speech and typed text to utterance events and world
# updates. aura_sound_text (the interpreter and the endpointer) needs nothing else; the
# recognizer needs PocketSphinx (scripts/setup.sh: libpocketsphinx-dev, pocketsphinx-en-us),
# and without it the plugin is not built. Microphone input needs ALSA (libasound2-dev);
# without it the plugin is built without the "alsa" input.
add_library(aura_sound_text STATIC src/interpret.cpp src/endpoint.cpp src/echo.cpp)
target_include_directories(aura_sound_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_sound_text PUBLIC aura_plugin_support aura_task)
set_target_properties(aura_sound_text PROPERTIES POSITION_INDEPENDENT_CODE ON)

find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(POCKETSPHINX pocketsphinx sphinxbase)
  pkg_check_modules(ALSA alsa)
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
target_link_libraries(aura_sound_core PUBLIC aura_sound_text aura_task nlohmann_json::nlohmann_json PRIVATE ${POCKETSPHINX_LIBRARIES})
target_compile_definitions(aura_sound_core PRIVATE AURA_SPHINX_MODEL_DIR="/usr/share/pocketsphinx/model/en-us")
set_target_properties(aura_sound_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(ALSA_FOUND)
  target_sources(aura_sound_core PRIVATE src/alsa_capture.cpp)
  target_include_directories(aura_sound_core SYSTEM PRIVATE ${ALSA_INCLUDE_DIRS})
  target_link_libraries(aura_sound_core PRIVATE ${ALSA_LIBRARIES})
  target_compile_definitions(aura_sound_core PUBLIC AURA_SOUND_ALSA=1)
else()
  message(STATUS "sound monitor: ALSA not found, built without microphone input")
endif()

# The optional audio-LLM recognizer (auraplug/sound/audio_llm.hpp), through the model service.
target_sources(aura_sound_core PRIVATE src/audio_llm.cpp)
target_link_libraries(aura_sound_core PUBLIC aura_model)

aura_add_plugin(sound SOURCES src/plugin.cpp LIBRARIES aura_sound_core)
