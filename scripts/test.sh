#!/usr/bin/env bash
# Sets everything up, builds with a CMake preset (default: "default") and runs its tests.
#   scripts/test.sh            Release build, all tests (what the README and CI run)
#   scripts/test.sh asan       the ASan+UBSan build of the tests
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-default}"
# ccache keys on paths relative to the checkout, so fresh clones reuse earlier builds.
export CCACHE_BASEDIR="$PWD"
# Precompiled headers (cmake/AuraPrecompiledHeaders.cmake) are cacheable only with these.
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
scripts/setup.sh
cmake --preset "$preset"
cmake --build --preset "$preset"
ctest --preset "$preset"
