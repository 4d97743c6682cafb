#!/usr/bin/env bash
# Runs every benchmark program (or the ones named) pinned to one CPU core and writes, per
# program, Google Benchmark's JSON with every repetition, then one markdown table of the
# CPU-time and wall-time medians with their spread (min-max over the repetitions), the
# medians of the benchmarks' own counters, and the load average the run saw. docs/performance.md quotes figures measured this way.
#
#   scripts/bench.sh [--build DIR] [--core N] [--reps N] [--out DIR] [bench_name ...]
#
# Defaults: build/default, core 1, 5 repetitions, out bench-results/<date>. Needs python3
# for the table (the JSON is written without it).
set -euo pipefail
cd "$(dirname "$0")/.."

build=build/default core=1 reps=5 out="bench-results/$(date -u +%Y%m%dT%H%M%SZ)"
names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --core) core="$2"; shift 2 ;;
    --reps) reps="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "bench.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) names+=("$1"); shift ;;
  esac
done
if [[ ${#names[@]} -eq 0 ]]; then
  for program in "$build"/bin/bench_*; do names+=("$(basename "$program")"); done
fi
if [[ ${#names[@]} -eq 0 ]]; then
  echo "bench.sh: no bench_* programs in $build/bin (build the default preset first)" >&2
  exit 2
fi
mkdir -p "$out"

for name in "${names[@]}"; do
  program="$build/bin/$name"
  [[ -x "$program" ]] || { echo "bench.sh: $program is not built" >&2; exit 2; }
  echo "bench.sh: $name on core $core, $reps repetitions (load $(cut -d' ' -f1-3 /proc/loadavg))" >&2
  taskset -c "$core" "$program" --benchmark_repetitions="$reps" \
    --benchmark_out="$out/$name.json" --benchmark_out_format=json >"$out/$name.log" 2>&1 ||
    { echo "bench.sh: $name failed, see $out/$name.log" >&2; exit 1; }
  echo "$name $(cut -d' ' -f1-3 /proc/loadavg)" >>"$out/load.txt"
done

python3 - "$out" "$core" "$reps" <<'EOF'
import json, pathlib, statistics, sys
out, core, reps = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3]
loads = dict(line.split(" ", 1) for line in (out / "load.txt").read_text().splitlines())
STANDARD = {"family_index", "per_family_instance_index", "repetitions", "repetition_index", "threads",
            "iterations", "real_time", "cpu_time"}
def fmt(ns):
    return f"{ns / 1e6:.3g} ms" if ns >= 1e6 else (f"{ns / 1e3:.3g} µs" if ns >= 1e3 else f"{ns:.3g} ns")
rows = [f"Pinned to core {core}, {reps} repetitions, CPU and wall medians with min-max.", "",
        "| program | benchmark | CPU median (min-max) | wall median (min-max) | counters (medians) | load after |",
        "|---|---|---|---|---|---|"]
for path in sorted(out.glob("bench_*.json")):
    runs = {}
    for b in json.loads(path.read_text())["benchmarks"]:
        if b.get("run_type") != "iteration" or b.get("error_occurred"):
            continue
        scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
        counters = {k: v for k, v in b.items() if k not in STANDARD and isinstance(v, (int, float))}
        runs.setdefault(b["run_name"], []).append((b["cpu_time"] * scale, b["real_time"] * scale, counters))
    for name, samples in runs.items():
        cpu, wall = [s[0] for s in samples], [s[1] for s in samples]
        keys = sorted({k for s in samples for k in s[2]})
        counters = ", ".join(f"{k} {statistics.median([s[2][k] for s in samples if k in s[2]]):.4g}" for k in keys)
        rows.append(f"| {path.stem} | `{name}` | {fmt(statistics.median(cpu))} ({fmt(min(cpu))}-{fmt(max(cpu))}) "
                    f"| {fmt(statistics.median(wall))} ({fmt(min(wall))}-{fmt(max(wall))}) | {counters} "
                    f"| {loads.get(path.stem, '?')} |")
(out / "summary.md").write_text("\n".join(rows) + "\n")
print("\n".join(rows))
EOF
echo "bench.sh: $out/summary.md" >&2
