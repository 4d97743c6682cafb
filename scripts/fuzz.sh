#!/usr/bin/env bash
# Builds every libFuzzer target (the clang "fuzz" preset) and runs each for a bounded time
# on a scratch copy of its seed corpus tests/fuzz/corpus/<target>/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 30)
# A crash, leak or sanitizer report fails the script and leaves the reproducer in
# build/fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
export CCACHE_BASEDIR="$PWD"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target aura_fuzzers
mkdir -p build/fuzz/artifacts
shopt -s nullglob
targets=(build/fuzz/bin/fuzz_*)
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
    -artifact_prefix="build/fuzz/artifacts/${name}-" 2>&1 | tail -n 12
  rm -rf "$corpus"
done
echo "fuzz: ${#targets[@]} targets ran without a finding"
