// aura/runtime/run_options.hpp -- how one run of a task is driven (aura-host's flags).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace aura::runtime {

// live: wall clock, slow monitors in the background, frames dropped when behind.
// offline_blocking: media time, as fast as possible, every due monitor awaited.
// offline_latency: media time; a slow monitor's evidence lands at t + its latency_s and
//   the monitor stays busy until then, so a score shows what a slow model costs live.
enum class ClockMode { live, offline_blocking, offline_latency };
const char* to_string(ClockMode mode);

struct RunOptions {
  std::string source;  // --source: a path or camera:N
  ClockMode clock = ClockMode::offline_blocking;
  std::optional<std::filesystem::path> out_dir;  // --out; nothing written when absent
  long max_cycles = 0;           // 0 = the profile's loop.max_cycles (0 there = unlimited)
  double decide_every_s = 1.0;   // the engine also runs on this timer, digest unchanged
  double snapshot_every_s = 1.0;  // snapshots.jsonl rate (0 = every cycle)
  int max_consecutive_failures = 3;  // a monitor failing this often in a row is degraded
  unsigned worker_threads = 2;   // the monitor thread pool
  double pace_speed = 0.0;       // offline clocks: play media at this multiple of real time (0 = as fast as possible)
  bool print_decisions = true;   // decisions with their traces on stdout as they happen
  bool progress = true;          // offline progress on stderr
  std::vector<std::string> overrides;  // the --set edits the task was loaded with (read_task's "overrides")
};

}  // namespace aura::runtime
