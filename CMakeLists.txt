cmake_minimum_required(VERSION 3.25)
project(aura VERSION 0.1.0 DESCRIPTION "AURA: proactive robotic assistance framework" LANGUAGES C CXX)

option(AURA_BUILD_TESTS "Build the test suite" ON)
option(AURA_BUILD_BENCHMARKS "Build the Google Benchmark programs under tests/bench" ON)
option(AURA_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(AURA_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(AURA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(AuraCompiler)
include(AuraDependencies)

# Build-tree layout mirrors the install layout so that aura-host finds its plugins at
# <exe dir>/../lib/aura/plugins in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(AURA_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/aura/plugins)
set(AURA_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/aura/plugins)

add_subdirectory(sdk)
add_custom_target(aura_plugins)  # every first-party plugin; aura_add_plugin() adds itself
include(${PROJECT_SOURCE_DIR}/cmake/AuraPlugin.cmake)
add_subdirectory(core)
add_subdirectory(plugins)

include(AuraTesting)
if(AURA_BUILD_TESTS OR AURA_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(AuraPrecompiledHeaders)
aura_precompile_headers()
