#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job: aura-host on the hand-layup task
# with its embedded defaults. Extra arguments go to aura-host.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset default
cmake --build --preset default --target aura-host aura_plugins
exec build/default/bin/aura-host --task tasks/hand_layup "$@"
