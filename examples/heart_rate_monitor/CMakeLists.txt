# An AURA monitor in plain C, built out of tree against the installed SDK:
#   cmake -S examples/heart_rate_monitor -B build-hr -DCMAKE_PREFIX_PATH=<AURA install prefix>
#   cmake --build build-hr        -> build-hr/aura_heart_rate_monitor.so
cmake_minimum_required(VERSION 3.20)
project(heart_rate_monitor VERSION 1.0.0 LANGUAGES C)

find_package(AuraSDK 0.1 REQUIRED)
aura_add_plugin(heart_rate_monitor SOURCES heart_rate_monitor.c)
set_target_properties(aura_plugin_heart_rate_monitor PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
