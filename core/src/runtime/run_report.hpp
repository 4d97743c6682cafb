// run_report.hpp (private to aura_runtime) -- what a run tells about itself.
//
// While it runs: the published status (at most every 50 ms, RuntimeControl), the progress
// line on stderr (offline, every 2 s), world snapshots at the configured rate, and the
// cycle times. At the end: the last snapshot, predicted_track.json (the robot's skill
// runs) and summary.json (monitor health, decisions by type, skills, evidence sources,
// evidence accounting, safety stops, timing). Everything but summary.json's "timing" is
// deterministic offline. summary.json is also rewritten (atomically, "final": false) at
// most every sync period while the run goes (checkpoint), so a killed run leaves one.
// THREAD: cycle thread only.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/source/frame_source.hpp"
#include "aura/runtime/run_clock.hpp"
#include "aura/runtime/run_options.hpp"
#include "aura/runtime/run_outputs.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/runtime/runtime_services.hpp"
#include "aura/runtime/skill_dispatcher.hpp"
#include "aura/task/task.hpp"
#include "aura/world/world_model.hpp"
#include "isolation_watch.hpp"

namespace aura::runtime {

using source::FrameSource;

class DecisionPipeline;
class MonitorScheduler;

// Every stop sent to the robot during the run, for the summary's "safety" section.
struct SafetyLog {
  double watchdog_s = 0.0;               // the watchdog's deadline (0: off)
  std::vector<nlohmann::json> stops;     // one per stop: origin, t, cycle, skill, ...
  std::vector<nlohmann::json> holds;     // one per hold for a degraded monitor: reason, t, cycle, until_t
  std::vector<double> latency_ms;        // safety stops with a cause: wall ms from the write
  std::vector<double> latency_cycles;    // ... and cycles from it
};

class RunReport {
 public:
  RunReport(const task::Task& task, const RunOptions& options, const FrameSource& source,
            const world::WorldModel& world, const RunClock& clock, RunOutputs& outputs, RuntimeControl& control,
            const SkillDispatcher& dispatcher, const MonitorScheduler& scheduler, const DecisionPipeline& decisions,
            const SafetyLog& safety, const RuntimeServices& services);

  void cycle_time(std::chrono::steady_clock::duration d) {
    cycle_us_.push_back(std::chrono::duration<double, std::micro>(d).count());
  }
  void write_snapshot(double t);
  void progress(double t);
  void publish_status(double t, bool force = false);
  // summary.json as of now ("final": false), when a sync period has passed since the last.
  void checkpoint(std::uint64_t cycles, double t);
  // Evidence emitted after the last commit, per source (never folded), for the summary.
  void set_after_last_commit(std::map<std::string, std::uint64_t> counts) { after_last_commit_ = std::move(counts); }
  // summary.json's "teleop" (TeleopControl::summary), as of the last change.
  void set_teleop(nlohmann::json teleop) { teleop_ = std::move(teleop); }
  // summary.json's "isolation" is `watch`'s summary as of each summary written (the
  // watch outlives the report's use).
  void set_isolation_watch(const IsolationWatch& watch) { isolation_ = &watch; }
  // The last snapshot, predicted_track.json and summary.json (also result.summary).
  void finish(RunResult& result, double last_t);

 private:
  nlohmann::json summary(const RunResult& result, double duration) const;
  nlohmann::json monitors_summary(nlohmann::json& timing) const;
  nlohmann::json safety_summary() const;
  nlohmann::json evidence_summary() const;

  const task::Task& task_;
  const RunOptions& options_;
  const FrameSource& source_;
  const world::WorldModel& world_;
  const RunClock& clock_;
  RunOutputs& outputs_;
  RuntimeControl& control_;
  const SkillDispatcher& dispatcher_;
  const MonitorScheduler& scheduler_;
  const DecisionPipeline& decisions_;
  const SafetyLog& safety_;
  const RuntimeServices& services_;
  std::map<std::string, std::uint64_t> after_last_commit_;
  nlohmann::json teleop_ = {{"sessions", nlohmann::json::array()}, {"interventions", nlohmann::json::array()}};
  const IsolationWatch* isolation_ = nullptr;
  std::chrono::steady_clock::time_point next_checkpoint_{};  // {}: no cycle yet
  bool checkpoint_failed_ = false;
  std::vector<double> cycle_us_;  // the framework's own time per cycle (no decode, no pacing)
  double last_snapshot_t_ = -1e300;
  std::chrono::steady_clock::time_point next_progress_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point next_status_{};
};

}  // namespace aura::runtime
