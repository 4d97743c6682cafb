# Compiler flags for every target of the project. Third-party headers come in as SYSTEM
# includes (imported targets do this by default), so these warnings cover our code only.
add_compile_options(-Wall -Wextra -Wpedantic)
if(AURA_WERROR)
  add_compile_options(-Werror)
endif()
if(AURA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 reports maybe-uninitialized inside libstdc++ (std::function in std::regex) once
  # the sanitizers instrument the code: a false positive the unsanitized -O3 build, which
  # keeps the warning, does not show.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
find_program(AURA_CCACHE ccache)
if(AURA_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${AURA_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${AURA_CCACHE})
endif()
