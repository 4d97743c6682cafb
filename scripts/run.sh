#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job: aura-host on the hand-layup task
# with its embedded defaults -- the workspace twin as camera and operator, perception,
# replay intent, the hybrid engine, the simulated robot (docs/twin.md) -- writing its
# outputs and timeline.png to runs/default. Extra arguments go to aura-host.
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR="$PWD"
# Precompiled headers (cmake/AuraPrecompiledHeaders.cmake) are cacheable only with these.
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
scripts/setup.sh
cmake --preset default
cmake --build --preset default --target aura-host aura_plugins
exec build/default/bin/aura-host --task tasks/hand_layup --out runs/default "$@"
