#include "run_report.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include <spdlog/spdlog.h>

#include "decision_pipeline.hpp"
#include "monitor_scheduler.hpp"
#include "skill_ledger.hpp"

namespace aura::runtime {

namespace {

double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

nlohmann::json latency_summary(const std::vector<double>& ms) {
  return {{"p50", percentile(ms, 50)}, {"p90", percentile(ms, 90)}, {"p99", percentile(ms, 99)}, {"max", max_of(ms)}};
}

nlohmann::json median_max(const std::vector<double>& v) { return {{"median", percentile(v, 50)}, {"max", max_of(v)}}; }

}  // namespace

RunReport::RunReport(const task::Task& task, const RunOptions& options, const FrameSource& source,
                     const world::WorldModel& world, const RunClock& clock, RunOutputs& outputs,
                     RuntimeControl& control, const SkillDispatcher& dispatcher, const MonitorScheduler& scheduler,
                     const DecisionPipeline& decisions, const SafetyLog& safety, const RuntimeServices& services)
    : task_(task),
      options_(options),
      source_(source),
      world_(world),
      clock_(clock),
      outputs_(outputs),
      control_(control),
      dispatcher_(dispatcher),
      scheduler_(scheduler),
      decisions_(decisions),
      safety_(safety),
      services_(services) {}

void RunReport::write_snapshot(double t) {
  if (!options_.out_dir && !options_.tap) return;  // a tap (the MQTT publisher) takes them without --out
  if (options_.snapshot_every_s > 0 && t - last_snapshot_t_ < options_.snapshot_every_s - 1e-9) return;
  last_snapshot_t_ = t;
  outputs_.snapshot(world_.to_json());
}

void RunReport::progress(double t) {
  if (!options_.console.progress || options_.clock == ClockMode::live) return;
  const auto now = std::chrono::steady_clock::now();
  if (now < next_progress_) return;
  next_progress_ = now + std::chrono::seconds(2);
  options_.console.progress(RunProgress{.t = t,
                                        .duration_s = source_.info().duration_s,
                                        .cycle = world_.cycle(),
                                        .decisions = decisions_.ticks(),
                                        .skills = dispatcher_.finished().size()});
}

void RunReport::publish_status(double t, bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now < next_status_) return;
  next_status_ = now + std::chrono::milliseconds(50);
  nlohmann::json monitors = nlohmann::json::object();
  for (const auto& runner : scheduler_.runners()) monitors[runner->name()] = runner->status_json();
  nlohmann::json robot = {{"busy", dispatcher_.busy()}};
  if (const auto& run = dispatcher_.current()) {
    robot["skill"] = run->skill;
    robot["run"] = run->run;
    robot["started"] = run->start_t;
    robot["progress"] = run->progress;
    robot["parameters"] = run->parameters;
  }
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : dispatcher_.finished())
    runs.push_back({{"skill", run.skill}, {"start", run.start_t}, {"end", run.end_t}, {"state", run_state_name(run.state)}});
  control_.publish_status({{"t", t},
                           {"cycle", world_.cycle()},
                           {"monitors", monitors},
                           {"robot", robot},
                           {"runs", runs},
                           {"decisions", decisions_.recent()},
                           {"decisions_total", decisions_.ticks()}});
}

void RunReport::finish(RunResult& result, double last_t) {
  if (options_.out_dir && result.cycles > 0 && last_snapshot_t_ < last_t) outputs_.snapshot(world_.to_json());
  result.annotations = source_.info().annotations;
  try {
    result.ground_truth = source_.ground_truth();
  } catch (const std::exception& e) {
    // The twin's ground truth replays its robot, which may refuse what ended the run: the
    // outputs are still finalized, without it.
    spdlog::warn("the source's ground truth is not available: {}", e.what());
  }
  const double fps = source_.info().fps;
  const double duration = source_.info().duration_s.value_or(last_t + (fps > 0 ? 1.0 / fps : 0.0));
  nlohmann::json events = nlohmann::json::array();
  for (const auto& run : dispatcher_.finished()) {
    if (run.operator_motion) continue;  // an operator's robot command is no intervention
    const double start = std::clamp(run.start_t, 0.0, duration);
    const double end = std::clamp(run.end_t, 0.0, duration);
    if (end <= start) continue;
    nlohmann::json event = {{"skill", run.skill}, {"start", start}, {"end", end}};
    if (auto arguments = chosen_arguments(task_, run); !arguments.empty()) event["parameters"] = std::move(arguments);
    events.push_back(std::move(event));
  }
  outputs_.write_json("predicted_track.json", {{"duration", duration}, {"events", events}});
  result.summary = summary(result, duration);
  result.summary["final"] = true;
  outputs_.write_json("summary.json", result.summary);
  outputs_.flush();
}

void RunReport::checkpoint(std::uint64_t cycles, double t) {
  if (!options_.out_dir || checkpoint_failed_) return;
  const auto now = std::chrono::steady_clock::now();
  if (next_checkpoint_ != std::chrono::steady_clock::time_point{} && now < next_checkpoint_) return;
  next_checkpoint_ = now + outputs_.sync_period();
  RunResult partial;
  partial.cycles = cycles;
  nlohmann::json value = summary(partial, source_.info().duration_s.value_or(t));
  value["stopped_by"] = nullptr;  // still running
  value["final"] = false;
  try {
    outputs_.write_json("summary.json", value);
  } catch (const std::exception& e) {
    checkpoint_failed_ = true;  // the run goes on; finish() tries once more
    spdlog::error("summary.json not updated during the run: {}", e.what());
  }
}

// summary.json's "evidence": what the limits dropped and what came too late to count.
nlohmann::json RunReport::evidence_summary() const {
  nlohmann::json rate_limited = nlohmann::json::object(), not_logged = nlohmann::json::object(),
                 late = nlohmann::json::object();
  for (const auto& [name, n] : services_.rate_limited()) rate_limited[name] = n;
  for (const auto& [name, n] : outputs_.evidence_not_logged()) not_logged[name] = n;
  for (const auto& [name, n] : after_last_commit_) late[name] = n;
  // Refused at the C ABI: not a JSON object, or a view holding a NUL byte.
  nlohmann::json invalid = nlohmann::json::object();
  for (const auto& runner : scheduler_.runners())
    if (const auto n = runner->instance().emit_counters().invalid; n > 0) invalid[runner->name()] = n;
  return {{"rate_limited", rate_limited},
          {"invalid", invalid},
          {"not_logged", not_logged},
          {"after_last_commit", late},
          {"log_bytes", outputs_.evidence_bytes()},
          {"log_max_bytes", outputs_.evidence_max_bytes()}};
}

// summary.json's "monitors" (health per monitor); their latencies go to `timing`.
nlohmann::json RunReport::monitors_summary(nlohmann::json& timing) const {
  nlohmann::json monitors = nlohmann::json::object();
  timing = nlohmann::json::object();
  for (const auto& runner : scheduler_.runners()) {
    const auto h = runner->health();
    monitors[runner->name()] = {{"calls", h.calls},
                                {"skipped_rate", h.skipped_rate},
                                {"skipped_gate", h.skipped_gate},
                                {"dropped_busy", h.dropped_busy},
                                {"failures", h.failures},
                                {"degraded", h.degraded},
                                {"degradations", h.degradations},
                                {"slow", runner->schedule().slow},
                                {"last_error", h.last_error}};
    if (const auto iso = runner->instance().isolation())
      monitors[runner->name()]["isolation"] = {{"restarts", iso->restarts}, {"max_restarts", iso->max_restarts},
                                               {"faults", iso->faults}, {"down", iso->down},
                                               {"gave_up", iso->gave_up}, {"degradations", h.degradations}};
    timing[runner->name()] = {{"latency_ms", latency_summary(h.latencies_ms)}, {"stale", h.stale}};
  }
  return monitors;
}

// Deterministic offline (cycles); the wall-clock side is timing.safety.
nlohmann::json RunReport::safety_summary() const {
  return {{"rules", task_.profile.safety_rules.size()},
          {"watchdog_s", safety_.watchdog_s},
          {"stops", safety_.stops},
          {"holds", safety_.holds},
          {"latency", {{"stops_with_cause", safety_.latency_cycles.size()}, {"cycles", median_max(safety_.latency_cycles)}}}};
}

nlohmann::json RunReport::summary(const RunResult& result, double duration) const {
  nlohmann::json timing_monitors;
  const nlohmann::json monitors = monitors_summary(timing_monitors);
  std::vector<std::string> degraded;
  for (const auto& runner : scheduler_.runners())
    if (monitors[runner->name()]["degraded"].get<bool>()) degraded.push_back(runner->name());
  nlohmann::json skills = nlohmann::json::array();
  for (const auto& run : dispatcher_.finished()) {
    nlohmann::json entry = {{"skill", run.skill}, {"start", run.start_t}, {"end", run.end_t},
                            {"state", run_state_name(run.state)}, {"message", run.message}};
    if (auto arguments = chosen_arguments(task_, run); !arguments.empty()) entry["parameters"] = std::move(arguments);
    if (run.operator_motion) entry["operator"] = true;  // a robot command or teleoperation: no intervention
    skills.push_back(std::move(entry));
  }
  nlohmann::json sources = nlohmann::json::object();
  for (const auto& [name, s] : world_.source_stats()) {
    sources[name] = {{"submitted", s.submitted}, {"applied", s.applied}, {"partially_applied", s.partially_applied},
                     {"rejected", s.rejected}, {"last_rejection", s.last_rejection}};
  }
  return {
      {"task", task_.name},
      {"source", {{"kind", source_.info().kind}, {"location", source_.info().location}, {"fps", source_.info().fps}}},
      {"clock", to_string(options_.clock)},
      {"cycles", result.cycles},
      {"media_duration_s", duration},
      {"stopped_by", result.stopped_by},
      {"hung_monitors", result.hung_monitors},
      {"error", result.error},
      {"complete", world_.complete()},
      {"decisions", {{"ticks", decisions_.ticks()}, {"by_type", decisions_.by_type()}}},
      {"skills", skills},
      {"monitors", monitors},
      {"degraded_monitors", degraded},
      {"evidence_sources", sources},
      {"evidence", evidence_summary()},
      {"safety", safety_summary()},
      {"teleop", teleop_},
      {"isolation", isolation_ ? isolation_->summary() : nlohmann::json::object()},
      {"timing",
       {{"wall_s", std::chrono::duration<double>(clock_.wall_elapsed()).count()},
        {"cycle_us", {{"p50", percentile(cycle_us_, 50)}, {"p99", percentile(cycle_us_, 99)}, {"max", max_of(cycle_us_)}}},
        {"monitors", timing_monitors},
        {"safety", {{"stop_latency_ms", median_max(safety_.latency_ms)}, {"each_ms", safety_.latency_ms}}}}},
  };
}

}  // namespace aura::runtime
