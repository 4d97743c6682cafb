// aura/runtime/run_options.hpp -- how one run of a task is driven (aura-host's flags).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aura/runtime/cycle_tap.hpp"
#include "aura/runtime/stop_request.hpp"

namespace aura::runtime {

// live: wall clock, slow monitors in the background, frames dropped when behind.
// offline_blocking: media time, as fast as possible, every due monitor awaited.
// offline_latency: media time; a slow monitor's evidence lands at t + its latency_s and
//   the monitor stays busy until then, so a score shows what a slow model costs live.
enum class ClockMode { live, offline_blocking, offline_latency };
const char* to_string(ClockMode mode);

// Where a run is, for a progress line.
struct RunProgress {
  double t = 0.0;                         // media time (s)
  std::optional<double> duration_s;       // the source's length, when known
  std::uint64_t cycle = 0;
  std::uint64_t decisions = 0;            // decide() calls so far
  std::size_t skills = 0;                 // skill runs finished
};

// What a run tells a person as it goes. The host supplies the writers (aura-host prints to
// its console); an empty function reports nothing. Called on the cycle thread.
struct RunConsole {
  // A decision whose type or skill differs from the last one reported, with its trace on
  // one line.
  std::function<void(double t, std::string_view type, std::string_view skill, std::string_view trace)> decision;
  // Offline runs only, at most every 2 s of wall time.
  std::function<void(const RunProgress&)> progress;
};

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
  RunConsole console;            // decisions and progress as they happen (none by default)
  const StopRequest* stop = nullptr;  // ends the run when requested (the host's signals); not owned
  std::vector<std::string> overrides;  // the --set edits the task was loaded with (read_task's "overrides")
  std::shared_ptr<CycleTap> tap;       // sees frames, logged rows and the result (aura-host --record); none when null
};

}  // namespace aura::runtime
