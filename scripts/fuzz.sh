#!/usr/bin/env bash
# Builds every libFuzzer target (part of the clang "asan" preset, so CI's sanitizer build
# already holds them) and runs each for a bounded time on a scratch copy of its seed
# corpus tests/fuzz/corpus/<target>/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 30)
# A crash, leak or sanitizer report fails the script and leaves the reproducer in
# build/asan/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
export CCACHE_BASEDIR="$PWD"
# Precompiled headers (cmake/AuraPrecompiledHeaders.cmake) are cacheable only with these.
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
# See tests/support/lsan.supp for why the __tls_get_addr interceptor is off.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}intercept_tls_get_addr=0"
cmake --preset asan >/dev/null
cmake --build --preset asan --target aura_fuzzers
mkdir -p build/asan/artifacts
shopt -s nullglob
targets=(build/asan/bin/fuzz_*)
if ((${#targets[@]} == 0)); then
  echo "fuzz: no fuzz targets built" >&2
  exit 1
fi
for bin in "${targets[@]}"; do
  name="$(basename "$bin")"
  corpus="$(mktemp -d)"
  if [[ -d "tests/fuzz/corpus/$name" ]]; then cp -r "tests/fuzz/corpus/$name/." "$corpus/"; fi
  echo "fuzz: $name for ${seconds}s"
  "$bin" "$corpus" -max_total_time="$seconds" -print_final_stats=1 \
    -artifact_prefix="build/asan/artifacts/${name}-" 2>&1 | tail -n 12
  rm -rf "$corpus"
done
echo "fuzz: ${#targets[@]} targets ran without a finding"
