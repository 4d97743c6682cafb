#!/usr/bin/env bash
# Installs the Debian packages that AURA's build, tests and tools need. Idempotent: it
# only calls apt-get when something is missing. Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config clang
  libboost-dev libboost-filesystem-dev
  libeigen3-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  catch2 libcli11-dev libcurl4-openssl-dev libssl-dev libbenchmark-dev
  libopencv-dev libopencv-contrib-dev ffmpeg graphviz
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
