#!/usr/bin/env bash
# Installs the Debian packages that AURA's build, tests and tools need. Idempotent: it
# only calls apt-get when something is missing. Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config clang
  libboost-dev libboost-filesystem-dev
  libeigen3-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  catch2 libcli11-dev libcurl4-openssl-dev libssl-dev libbenchmark-dev
  libopencv-dev libavformat-dev libavcodec-dev libhdf5-dev hdf5-tools libopencv-contrib-dev ffmpeg graphviz
  libpocketsphinx-dev pocketsphinx-en-us espeak-ng libespeak-ng-dev libasound2-dev
  chromium
  libfcl-dev libompl-dev json-schema-test-suite
  mosquitto mosquitto-clients libmosquitto-dev openssl
  libspnav-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node for the dashboard's browser test; any install that provides the commands will do.
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# playwright-core for tests/e2e/dashboard, exactly as locked (it downloads no browser;
# the test drives Debian's chromium). Skipped when the locked version is already there.
e2e="$(cd "$(dirname "$0")/.." && pwd)/tests/e2e/dashboard"
locked=$(node -e 'console.log(require(process.argv[1]).packages["node_modules/playwright-core"].version)' "$e2e/package-lock.json")
installed=$(node -e 'try { console.log(require(process.argv[1]).version) } catch { console.log("") }' \
  "$e2e/node_modules/playwright-core/package.json")
if [[ "$installed" != "$locked" ]]; then
  echo "setup: npm ci in tests/e2e/dashboard (playwright-core $locked)"
  (cd "$e2e" && npm ci --no-audit --no-fund --loglevel=error)
fi

# The LeRobot export's Parquet writer (tools/lerobot-parquet: apache-arrow, parquet-wasm) and
# its test's independent reader (tests/integration/lerobot_export: hyparquet), as locked.
root="$(cd "$(dirname "$0")/.." && pwd)"
for dir in "$root/tools/lerobot-parquet" "$root/tests/integration/lerobot_export"; do
  if ! (cd "$dir" && npm ls --all >/dev/null 2>&1); then
    echo "setup: npm ci in ${dir#"$root"/}"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  fi
done
