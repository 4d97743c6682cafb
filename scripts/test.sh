#!/usr/bin/env bash
# Sets everything up, builds with a CMake preset (default: "default") and runs its tests.
#   scripts/test.sh            Release build, all tests (what the README and CI run)
#   scripts/test.sh asan       the ASan+UBSan build of the tests
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-default}"
# ccache keys on paths relative to the checkout, so fresh clones reuse earlier builds.
export CCACHE_BASEDIR="$PWD"
scripts/setup.sh
cmake --preset "$preset"
cmake --build --preset "$preset"
ctest --preset "$preset"
