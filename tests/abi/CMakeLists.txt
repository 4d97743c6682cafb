# ABI tests: plugin.h compiles as strict C99, and every struct keeps its published layout.
add_library(aura_abi_c99 STATIC layout_c99.c)
target_link_libraries(aura_abi_c99 PRIVATE Aura::sdk)
target_include_directories(aura_abi_c99 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(aura_abi_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(aura_abi_c99 PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic)

aura_add_test(test_abi SOURCES layout_test.cpp sdk_test.cpp LIBRARIES aura_abi_c99 Aura::sdk)

# Plugins on older hosts (the loader with its host ABI injected), on the fixture plugins.
aura_add_test(test_abi_hosts SOURCES host_version_test.cpp LIBRARIES aura_plugin)
if(TARGET test_abi_hosts)
  add_dependencies(test_abi_hosts aura_fixture_plugins)
endif()
