# An AURA skill executor in C++ (aura/plugin.hpp), built out of tree against the installed SDK:
#   cmake -S examples/timed_executor -B build-te -DCMAKE_PREFIX_PATH=<AURA install prefix>
#   cmake --build build-te        -> build-te/aura_timed_executor.so
cmake_minimum_required(VERSION 3.20)
project(timed_executor VERSION 1.0.0 LANGUAGES CXX)

find_package(AuraSDK 0.1 REQUIRED)
aura_add_plugin(timed_executor SOURCES timed_executor.cpp)
