#include "aura/runtime/runtime.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <map>
#include <mutex>
#include <thread>

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <spdlog/spdlog.h>

#include "aura/plugin/task_plugins.hpp"
#include "aura/runtime/cycle_watchdog.hpp"
#include "aura/runtime/emergency_stop.hpp"
#include "aura/source/frame_source.hpp"
#include "aura/task/workflow_config.hpp"
#include "aura/runtime/monitor_runner.hpp"
#include "aura/runtime/robot_recovery.hpp"
#include "aura/runtime/run_clock.hpp"
#include "aura/runtime/run_outputs.hpp"
#include "aura/runtime/safety_guard.hpp"
#include "aura/runtime/skill_dispatcher.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"

namespace aura::runtime {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void handle_signal(int) { g_stop.store(true); }

constexpr const char* kRuntimeSource = "runtime";
constexpr const char* kEventSource = "events";
constexpr double kInlineBelowMs = 0.1;  // monitors typically faster than this run inline

const char* const kDecisionTypes[] = {"WAIT", "EXECUTE_ACTION", "ASK_HUMAN", "SPEAK", "COMPLETE_TASK", "ABORT"};

// What plugins get from host->read_task: the task as loaded plus the --set overrides, so
// a plugin that reloads the task from its folder sees the same profile.
std::string read_task_json(const task::Task& task, const std::vector<std::string>& overrides) {
  nlohmann::json json = task::to_read_task_json(task);
  json["overrides"] = overrides;
  return json.dump();
}

std::string absolute_text(const std::filesystem::path& path) {
  std::error_code ec;
  const auto abs = std::filesystem::absolute(path, ec);
  return (ec ? path : abs).lexically_normal().string();
}

// What plugins get from host->read_run (aura/plugin.h documents the shape).
std::string read_run_json(const task::Task& task, const RunOptions& options, const SourceInfo& source) {
  nlohmann::json src = {{"kind", source.kind},
                        {"location", source.location},
                        {"annotations", nullptr},
                        {"fps", source.fps},
                        {"duration_s", nullptr}};
  if (source.annotations) src["annotations"] = absolute_text(*source.annotations);
  if (source.duration_s) src["duration_s"] = *source.duration_s;
  return nlohmann::json{{"task_dir", absolute_text(task.dir)},
                        {"output_dir", options.out_dir ? nlohmann::json(absolute_text(*options.out_dir)) : nullptr},
                        {"clock", to_string(options.clock)},
                        {"source", std::move(src)}}
      .dump();
}

bool known_decision_type(const std::string& type) {
  return std::find(std::begin(kDecisionTypes), std::end(kDecisionTypes), type) != std::end(kDecisionTypes);
}

// The monitor calls of one cycle on the pool. Shared with the workers, so a call the
// cycle stopped waiting for (abandoned) still has its frames and its flag when it returns.
struct CallGroup {
  explicit CallGroup(const FrameSet& f, std::size_t calls) : frames(f), done(calls, false) {}
  const FrameSet frames;  // a copy: images are shared (cv::Mat), events copied
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<bool> done;
  void finish(std::size_t i) {
    std::lock_guard lock(mutex);
    done[i] = true;
    cv.notify_all();
  }
};

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", s);
  return buffer;
}

nlohmann::json latency_summary(const std::vector<double>& ms) {
  return {{"p50", percentile(ms, 50)}, {"p90", percentile(ms, 90)}, {"p99", percentile(ms, 99)},
          {"max", ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end())}};
}

std::string one_line_trace(const nlohmann::json& trace) {
  if (trace.is_string()) return trace.get<std::string>();
  if (!trace.is_array()) return trace.dump();
  std::string out;
  for (const auto& step : trace) {
    if (!out.empty()) out += " | ";
    out += step.is_string() ? step.get<std::string>() : step.dump();
  }
  return out;
}

}  // namespace

const char* to_string(ClockMode mode) {
  switch (mode) {
    case ClockMode::live: return "live";
    case ClockMode::offline_blocking: return "blocking";
    case ClockMode::offline_latency: return "latency";
  }
  return "?";
}

void install_signal_handlers() {
  std::signal(SIGINT, handle_signal);
  std::signal(SIGTERM, handle_signal);
}
bool stop_requested() { return g_stop.load(); }
void request_stop() { g_stop.store(true); }

// Members in construction order; the plugins go before the services they reference, the
// pool before the plugins it calls.
struct Runtime::State {
  const task::Task& task;
  RunOptions options;
  std::unique_ptr<FrameSource> source;
  RunClock clock;
  world::WorldModel world;
  RuntimeServices services;
  plugin::TaskPlugins plugins;
  std::vector<std::unique_ptr<MonitorRunner>> runners;
  EmergencyStop estop;  // before the dispatcher, which arms it, and the watchdog
  std::unique_ptr<SkillDispatcher> dispatcher;
  RunOutputs outputs;
  RuntimeControl control;
  SafetyGuard guard;
  // The monitor pool: worker_threads plus one spare per monitor, so an abandoned call that
  // holds a worker never starves the others. Not joined (released) when a call hangs.
  std::unique_ptr<boost::asio::thread_pool> pool;
  std::unique_ptr<CycleWatchdog> watchdog;  // during run() only
  double watchdog_s = 0.0;
  std::vector<nlohmann::json> safety_stops;  // for the summary: one per stop the host sent
  std::vector<double> stop_latency_ms, stop_latency_cycles;
  std::atomic<bool> signal_stop_sent{false};

  std::vector<DeferredEvidence> deferred;
  std::map<std::string, std::uint64_t> decisions_by_type;
  // skill -> {status, runs, last_start, last_end[, instances]}; see skill_patch().
  std::map<std::string, nlohmann::json> skill_status;
  std::uint64_t decision_ticks = 0;
  double last_decide_t = -1e300;
  double last_snapshot_t = -1e300;
  std::string last_printed;
  double last_t = 0.0;
  std::vector<double> cycle_us;  // the framework's own time per cycle (no decode, no pacing)
  std::chrono::steady_clock::time_point next_status{};
  std::deque<nlohmann::json> recent_decisions;  // for the published status

  State(const task::Task& t, RunOptions o, plugin::Registry& registry)
      : task(t),
        options(std::move(o)),
        source(open_source(options.source, SourceOptions{.task = &t})),
        clock(options.clock == ClockMode::live),
        world(world::world_spec_from_task(task)),
        services(world, clock, read_task_json(task, options.overrides),
                 read_run_json(task, options, source->info())),
        plugins(plugin::instantiate_task_plugins(effective_workflow(task.profile.workflow),
                                                 task.files.profile.string(), registry, services)),
        outputs(options.out_dir),
        guard(task) {
    if (!plugins.ok()) {
      std::string message = "the task's plugins could not all be loaded:";
      for (const auto& e : plugins.errors) message += "\n  " + e;
      throw std::runtime_error(message);
    }
    std::vector<plugin::SkillExecutorInstance*> executors;
    for (auto& e : plugins.skill_executors) executors.push_back(e.get());
    dispatcher = std::make_unique<SkillDispatcher>(task, executors, estop);
    make_runners();
    pool = std::make_unique<boost::asio::thread_pool>(std::max(1u, options.worker_threads) + runners.size());
    control.set_stop_handler([this](const std::string& origin, const std::string& reason) {
      const StopSent sent = estop.trigger(origin, reason);
      if (!sent.error.empty()) return CommandResult{false, "error", "the stop failed: " + sent.error};
      return CommandResult{true, "ok", sent.skill.empty() ? "the robot was idle" : "stopped '" + sent.skill + "'"};
    });
  }

  // A stop signal stops the robot once, from whichever thread sees it first (the cycle or
  // the watchdog).
  void stop_for_signal() {
    if (!signal_stop_sent.exchange(true)) estop.trigger("signal", "a stop signal (SIGINT/SIGTERM) ends the run");
  }

  // A monitor whose abandoned call has not returned (it holds a worker and its lock).
  static bool hung(const MonitorRunner& r) { return r.abandoned() && r.in_flight_ns() != 0; }
  bool any_hung() const {
    return std::any_of(runners.begin(), runners.end(), [](const auto& r) { return hung(*r); });
  }

  void make_runners() {
    std::vector<std::string> problems;
    for (auto& monitor : plugins.monitors) {
      const plugin::PluginUse* use = nullptr;
      for (const auto& u : task.profile.workflow.monitors)
        if (u.name == monitor->name()) use = &u;
      try {
        MonitorSchedule schedule = resolve_schedule(*use, monitor->capabilities());
        if (options.clock == ClockMode::offline_latency && schedule.slow && !schedule.latency_s) {
          problems.push_back("monitor '" + monitor->name() +
                             "' is slow and declares no latency_s: offline latency mode needs one "
                             "(set it in the plugin's capabilities or use --offline blocking)");
        }
        runners.push_back(std::make_unique<MonitorRunner>(*monitor, schedule, options.max_consecutive_failures));
      } catch (const std::exception& e) {
        problems.push_back(e.what());
      }
    }
    if (!problems.empty()) {
      std::string message = "monitors cannot be scheduled:";
      for (const auto& p : problems) message += "\n  " + p;
      throw std::runtime_error(message);
    }
  }

  // ---- the cycle ---------------------------------------------------------------------

  bool pace(const FrameSet& frames) {
    if (source->info().live) return true;
    if (options.clock != ClockMode::live) {
      // Offline, optionally paced: media time runs `pace_speed` times faster than the wall
      // clock (the run stays deterministic; nothing is dropped).
      if (options.pace_speed > 0)
        std::this_thread::sleep_until(clock.wall_start() + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                                               static_cast<double>(frames.t_ns) / options.pace_speed)));
      return true;
    }
    const auto due = clock.wall_start() + std::chrono::nanoseconds(frames.t_ns);
    const auto now = std::chrono::steady_clock::now();
    const auto period = std::chrono::duration<double>(1.0 / source->info().fps);
    if (now > due + period) return false;  // behind by more than a frame: drop it
    std::this_thread::sleep_until(due);
    return true;
  }

  void deliver_events(const FrameSet& frames, double t) {
    if (frames.events.empty()) return;
    nlohmann::json events = nlohmann::json::array();
    for (const auto& e : frames.events) {
      for (auto& runner : runners) runner->deliver_event(e);
      // Ground truth (step_state: the twin's or a recording's step states) and simulator
      // sensor streams (object_poses, object_attributes) reach the world model only as the
      // evidence a monitor makes of them (replay, sim_poses), never directly.
      const std::string type = e.value("type", std::string());
      if (type == "step_state" || type == "object_poses" || type == "object_attributes") continue;
      nlohmann::json event = e;
      event.erase("t");
      events.push_back(event);
    }
    if (!events.empty()) services.submit_from(kEventSource, t, {{"events", events}});
  }

  // How long the cycle waits for an awaited call of `r` (nullopt: until it returns).
  std::optional<double> call_deadline_s(const MonitorRunner& r) const {
    if (r.schedule().deadline_s) return r.schedule().deadline_s;
    if (task.profile.workflow.loop.monitor_deadline_s) return task.profile.workflow.loop.monitor_deadline_s;
    if (options.clock == ClockMode::live) return 2.0;
    return std::nullopt;
  }

  // A call may run on the cycle thread only when nothing bounds it: offline, no deadline.
  bool may_run_inline(const MonitorRunner& r) const {
    return options.clock != ClockMode::live && !call_deadline_s(r);
  }

  void run_monitors(const FrameSet& frames, double t) {
    std::vector<MonitorRunner*> awaited;
    for (auto& runner : runners) {
      if (!runner->due(frames, t, world)) continue;
      if (runner->schedule().slow && options.clock == ClockMode::live) {
        runner->set_busy(true);
        boost::asio::post(*pool, [r = runner.get(), copy = frames] {
          r->call(copy);
          r->set_busy(false);
        });
        continue;
      }
      awaited.push_back(runner.get());
    }
    if (awaited.empty()) return;
    const bool latency = options.clock == ClockMode::offline_latency;
    for (auto* r : awaited)
      if (latency && r->schedule().slow) services.begin_deferral(r->name(), t + *r->schedule().latency_s);
    // Cheap monitors run here; the others fan out to the pool (the order of evidence is
    // fixed by the world model and the evidence log, not by where a call ran).
    std::vector<MonitorRunner*> inline_calls, pooled;
    for (auto* r : awaited)
      (r->typical_ms() < kInlineBelowMs && may_run_inline(*r) ? inline_calls : pooled).push_back(r);
    if (pooled.size() == 1 && inline_calls.empty() && may_run_inline(*pooled.front())) inline_calls.swap(pooled);
    std::shared_ptr<CallGroup> group;
    if (!pooled.empty()) {
      group = std::make_shared<CallGroup>(frames, pooled.size());
      for (std::size_t i = 0; i < pooled.size(); ++i) {
        boost::asio::post(*pool, [r = pooled[i], group, i] {
          r->call(group->frames);
          group->finish(i);
        });
      }
    }
    for (auto* r : inline_calls) r->call(frames);
    if (group) await_calls(*group, pooled);
    for (auto* r : awaited) {
      if (!(latency && r->schedule().slow)) continue;
      for (auto& d : services.end_deferral(r->name())) deferred.push_back(std::move(d));
      r->set_busy_until(t + *r->schedule().latency_s);
    }
  }

  // Waits for the pooled calls; a call past its deadline (counted from posting) is
  // abandoned, and a stop signal abandons every call still in flight.
  void await_calls(CallGroup& group, const std::vector<MonitorRunner*>& pooled) {
    const std::int64_t posted = steady_ns();
    std::unique_lock lock(group.mutex);
    while (true) {
      bool waiting = false;
      const double elapsed_s = static_cast<double>(steady_ns() - posted) * 1e-9;
      for (std::size_t i = 0; i < pooled.size(); ++i) {
        if (group.done[i] || pooled[i]->abandoned()) continue;
        const auto deadline = call_deadline_s(*pooled[i]);
        if (stop_requested()) {
          stop_for_signal();
          pooled[i]->abandon("on_frame was still running when a stop signal ended the run");
        } else if (deadline && elapsed_s > *deadline) {
          pooled[i]->abandon("on_frame did not return within its deadline of " + seconds_text(*deadline) +
                             " s (a call that never returns cannot be ended in-process; run the monitor "
                             "with process isolation)");
        } else {
          waiting = true;
        }
      }
      if (!waiting) return;
      group.cv.wait_for(lock, std::chrono::milliseconds(5));
    }
  }

  // What the cycle is stuck in, for the watchdog (any thread).
  std::string describe_stall() const {
    std::string out;
    const std::int64_t now = steady_ns();
    for (const auto& r : runners) {
      const std::int64_t since = r->in_flight_ns();
      if (since == 0 || (r->schedule().slow && options.clock == ClockMode::live)) continue;
      if (!out.empty()) out += "; ";
      out += "monitor '" + r->name() + "' on_frame for " + seconds_text(static_cast<double>(now - since) * 1e-9) + " s";
    }
    return out.empty() ? std::string("the cycle (no monitor call in flight: the engine, an executor or the source)") : out;
  }

  void release_deferred(double t) {
    std::stable_sort(deferred.begin(), deferred.end(), [](const DeferredEvidence& a, const DeferredEvidence& b) {
      return std::tie(a.release_t, a.record.source, a.record.sequence) <
             std::tie(b.release_t, b.record.source, b.record.sequence);
    });
    auto due_end = std::find_if(deferred.begin(), deferred.end(),
                                [t](const DeferredEvidence& d) { return d.release_t > t + 1e-12; });
    for (auto it = deferred.begin(); it != due_end; ++it) services.release(std::move(*it));
    deferred.erase(deferred.begin(), due_end);
  }

  void apply_runtime(nlohmann::json patch, double t) {
    world::Evidence evidence;
    evidence.source = kRuntimeSource;
    evidence.t = t;
    evidence.patch = std::move(patch);
    const auto result = world.apply(evidence);
    for (const auto& r : result.rejections) spdlog::error("runtime write refused: {}", r.to_string());
    outputs.evidence({{"t", t}, {"source", kRuntimeSource}, {"sequence", 0}, {"patch", evidence.patch}});
  }

  // extensions.skills.<id>: the skill's last status, its runs and failures, and when the
  // last run started and ended. A run with arguments (a template the engine bound) is also
  // counted under "instances", one entry per argument set {parameters, status, runs,
  // failures, last_start, last_end} (failures: runs that ended failed or cancelled), so an
  // engine can stop retrying one failing move without blocking the template's other moves.
  nlohmann::json skill_patch(const std::string& skill, const nlohmann::json& parameters, const std::string& status,
                             double t) {
    nlohmann::json& entry = skill_status[skill];
    if (entry.is_null()) entry = {{"runs", 0}};
    const auto update = [&](nlohmann::json& e) {
      e["status"] = status;
      if (status == "running") {
        e["runs"] = e.value("runs", 0) + 1;
        e["last_start"] = t;
      } else {
        e["last_end"] = t;
        if (status == "failed" || status == "cancelled") e["failures"] = e.value("failures", 0) + 1;
      }
    };
    update(entry);
    if (parameters.is_object() && !parameters.empty()) {
      nlohmann::json& instances = entry["instances"];
      if (!instances.is_array()) instances = nlohmann::json::array();
      auto it = std::find_if(instances.begin(), instances.end(),
                             [&](const nlohmann::json& i) { return i["parameters"] == parameters; });
      if (it == instances.end()) {
        instances.push_back({{"parameters", parameters}, {"runs", 0}, {"failures", 0}});
        it = std::prev(instances.end());
      }
      update(*it);
    }
    return {{"extensions", {{"skills", {{skill, entry}}}}}};
  }

  void finish_run(const SkillRun& run, double t) {
    const std::string status = run_state_name(run.state);
    spdlog::info("skill '{}' {} after {:.1f} s{}{}", run.skill, status, run.end_t - run.start_t,
                 run.message.empty() ? "" : ": ", run.message);
    if (run.state == AURA_RUN_SUCCEEDED) {
      if (const task::Skill* skill = task.find_skill(run.skill)) {
        world::Evidence effects = world::skill_effects_evidence(world, *skill, t);
        const auto result = world.apply(effects);
        for (const auto& r : result.rejections)
          spdlog::error("effects of '{}' refused: {}", run.skill, r.to_string());
        outputs.evidence({{"t", t}, {"source", effects.source}, {"sequence", 0}, {"patch", effects.patch}});
      }
    }
    nlohmann::json patch = skill_patch(run.skill, run.parameters, status, t);
    patch["robot"] = {{"status", "idle"}};
    patch["events"] = nlohmann::json::array(
        {{{"type", "skill_" + status}, {"skill", run.skill}, {"message", run.message}}});
    apply_runtime(std::move(patch), t);
  }

  bool poll_skill(double t) {
    services.take_finished_runs();  // status() is the truth; the report only says "poll now"
    if (auto done = dispatcher->poll(t)) {
      finish_run(*done, t);
      return true;
    }
    return false;
  }

  void print_decision(const nlohmann::json& row) {
    if (!options.print_decisions) return;
    const std::string type = row.value("decision", "");
    const std::string action = row["action"].is_string() ? row["action"].get<std::string>() : "";
    const std::string key = type + ":" + action;
    if (key == last_printed) return;
    last_printed = key;
    std::printf("[t=%7.2f] %-14s %-28s %s\n", row.value("t", 0.0), type.c_str(), action.c_str(),
                one_line_trace(row.value("trace", nlohmann::json())).c_str());
    std::fflush(stdout);
  }

  void act(const nlohmann::json& row, double t) {
    const std::string type = row["decision"];
    if (type == "EXECUTE_ACTION") {
      const std::string skill = row["action"].is_string() ? row["action"].get<std::string>() : "";
      if (dispatcher->busy()) {
        spdlog::warn("decision EXECUTE_ACTION {} ignored: the robot is running '{}'", skill,
                     dispatcher->current()->skill);
        return;
      }
      if (const task::SafetyRule* rule = guard.holding()) {
        // Whatever the engine says, no motion starts while a safety rule holds.
        const std::string why = "refused by safety rule " + rule->id + ": " + rule->message;
        spdlog::warn("decision EXECUTE_ACTION {} {}", skill, why);
        apply_runtime({{"events", nlohmann::json::array({{{"type", "skill_rejected"}, {"skill", skill},
                                                          {"message", why}}})}},
                      t);
        return;
      }
      try {
        const nlohmann::json parameters = row.value("parameters", nlohmann::json::object());
        dispatcher->start(skill, parameters, t);
        nlohmann::json patch = skill_patch(skill, parameters, "running", t);
        patch["robot"] = {{"status", "busy"}};
        patch["events"] = nlohmann::json::array({{{"type", "skill_started"}, {"skill", skill}}});
        apply_runtime(std::move(patch), t);
      } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        apply_runtime({{"events", nlohmann::json::array({{{"type", "skill_rejected"}, {"skill", skill},
                                                          {"message", e.what()}}})}},
                      t);
      }
    } else if (type == "ABORT") {
      if (auto cancelled = dispatcher->cancel(t, "aborted: " + row.value("reason", std::string("safety")))) {
        finish_run(*cancelled, t);
      }
    } else if (type == "COMPLETE_TASK") {
      world.set_complete();
    } else if (type == "SPEAK" || type == "ASK_HUMAN") {
      const std::string text = row.value("message", row.value("reason", std::string()));
      apply_runtime({{"events", nlohmann::json::array({{{"type", type == "SPEAK" ? "robot_speech" : "robot_question"},
                                                        {"text", text}}})}},
                    t);
    }
  }

  // ---- safety: every committed cycle ----------------------------------------------------

  // Every safety rule after every commit (DESIGN §3). An ABORT rule that has just begun to
  // hold, or holds while the robot runs, stops the robot in this cycle: the ABORT is
  // recorded (origin "safety_guard"), the run cancelled (the executor stops its backend)
  // and the engine is not asked this cycle. Other rules' decisions (WAIT, ASK_HUMAN, SPEAK)
  // are the engine's: the digest covers their fields, so it runs in this cycle too.
  bool enforce_safety(double t) {
    if (guard.empty()) return false;
    for (const SafetyHit& hit : guard.check(world)) {
      if (hit.rule->decision != "ABORT" || (!hit.rising && !dispatcher->busy())) continue;
      const std::string skill = dispatcher->busy() ? dispatcher->current()->skill : std::string();
      std::optional<SkillRun> cancelled = dispatcher->cancel(t, "aborted: safety rule " + hit.rule->id);
      const std::int64_t sent_ns = steady_ns();
      nlohmann::json row = {{"t", t},
                            {"cycle", world.cycle()},
                            {"decision", "ABORT"},
                            {"action", nullptr},
                            {"target", nullptr},
                            {"confidence", 1.0},
                            {"origin", "safety_guard"},
                            {"rule", hit.rule->id},
                            {"reason", hit.rule->message},
                            {"trace", nlohmann::json::array({describe_hit(hit),
                                                             skill.empty() ? "robot idle: nothing to cancel"
                                                                           : "run '" + skill + "' cancelled, robot stop sent"})},
                            {"cause", {{"trigger", "safety"}}}};
      if (hit.cause) row["cause"].update(cause_json(*hit.cause));
      record(row);
      if (cancelled) finish_run(*cancelled, t);
      nlohmann::json stop = {{"origin", "safety"}, {"rule", hit.rule->id}, {"t", t}, {"cycle", world.cycle()},
                             {"skill", skill.empty() ? nlohmann::json() : nlohmann::json(skill)}};
      if (hit.cause) {
        const double cycles = static_cast<double>(world.cycle() - hit.cause->write.received_cycle);
        const double ms = static_cast<double>(sent_ns - hit.cause->write.received_ns) * 1e-6;
        stop["cause"] = cause_json(*hit.cause);
        stop["latency_cycles"] = cycles;  // the ms (wall time) are in timing.safety
        stop_latency_cycles.push_back(cycles);
        stop_latency_ms.push_back(ms);
      }
      safety_stops.push_back(std::move(stop));
      last_decide_t = t;
      world.publish();
      return true;
    }
    return false;
  }

  // Stops sent from other threads (an operator, the watchdog, a signal) since the last
  // cycle: each becomes a robot_stop event in the world model and a line in the summary;
  // the cancelled run itself is recorded by the next poll.
  void record_stops(double t) {
    for (const StopSent& sent : estop.take_sent()) {
      apply_runtime({{"events", nlohmann::json::array({{{"type", "robot_stop"},
                                                        {"origin", sent.origin},
                                                        {"reason", sent.reason},
                                                        {"skill", sent.skill},
                                                        {"error", sent.error}}})}},
                    t);
      safety_stops.push_back({{"origin", sent.origin}, {"reason", sent.reason}, {"t", t}, {"cycle", world.cycle()},
                              {"skill", sent.skill.empty() ? nlohmann::json() : nlohmann::json(sent.skill)},
                              {"error", sent.error}});
    }
  }

  static nlohmann::json median_max(const std::vector<double>& v) {
    return {{"median", percentile(v, 50)}, {"max", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())}};
  }

  // Deterministic offline (cycles); the wall-clock side is timing.safety.
  nlohmann::json safety_summary() const {
    return {{"rules", task.profile.safety_rules.size()},
            {"watchdog_s", watchdog_s},
            {"stops", safety_stops},
            {"latency", {{"stops_with_cause", stop_latency_cycles.size()}, {"cycles", median_max(stop_latency_cycles)}}}};
  }

  // ---- commands from outside (RuntimeControl) ------------------------------------------

  std::optional<std::string> safety_violation() {
    for (const auto& rule : task.profile.safety_rules) {
      if (world::evaluate(rule.condition, world).holds) return rule.id + ": " + rule.message;
    }
    return std::nullopt;
  }

  CommandResult command(const ExecuteSkill& c, double t) {
    if (!task.find_skill(c.skill)) return {false, "unknown_skill", "no skill '" + c.skill + "' in this task"};
    if (auto violation = safety_violation()) return {false, "safety", "refused by safety rule " + *violation};
    if (dispatcher->busy())
      return {false, "robot_busy", "the robot is running '" + dispatcher->current()->skill + "'"};
    nlohmann::json row = {{"t", t},
                          {"cycle", world.cycle()},
                          {"decision", "EXECUTE_ACTION"},
                          {"action", c.skill},
                          {"target", nullptr},
                          {"confidence", 1.0},
                          {"parameters", c.parameters},
                          {"origin", "operator"},
                          {"trace", nlohmann::json::array({"manual: operator request; safety rules clear; robot idle"})}};
    record(row);
    act(row, t);
    if (!dispatcher->busy()) return {false, "rejected", "the executor refused the skill (see the log)"};
    return {true, "ok", "started '" + c.skill + "'"};
  }

  CommandResult command(const StopRobot&, double t) {
    if (auto cancelled = dispatcher->cancel(t, "stopped by the operator")) {
      finish_run(*cancelled, t);
      return {true, "ok", "stopped '" + cancelled->skill + "'"};
    }
    return {true, "ok", "the robot was idle"};
  }

  // Typed text takes the path of speech when a monitor that interprets it is on (capability
  // "typed_input", the sound monitor): it maps the text and writes the utterance itself.
  // Without one, the text is a raw utterance event.
  CommandResult command(const Utterance& c, double t) {
    for (auto& runner : runners) {
      if (!runner->schedule().typed_input || !runner->enabled()) continue;
      runner->deliver_event({{"type", "typed_utterance"}, {"text", c.text}, {"channel", c.source}});
      return {true, "ok", "utterance passed to the monitor '" + runner->name() + "'"};
    }
    const nlohmann::json event = {{"type", "utterance"}, {"text", c.text}, {"channel", c.source}};
    for (auto& runner : runners) runner->deliver_event(event);
    services.submit_from(kEventSource, t, {{"events", nlohmann::json::array({event})}});
    return {true, "ok", "utterance queued as a raw event (no monitor takes typed input)"};
  }

  CommandResult command(const SetMonitorEnabled& c, double) {
    for (auto& runner : runners) {
      if (runner->name() != c.monitor) continue;
      runner->set_enabled(c.enabled);
      spdlog::info("monitor '{}' {} by the operator", c.monitor, c.enabled ? "enabled" : "disabled");
      return {true, "ok", std::string(c.enabled ? "enabled " : "disabled ") + c.monitor};
    }
    return {false, "unknown_monitor", "no running monitor '" + c.monitor + "'"};
  }

  // Refused while a safety rule holds or a skill runs; otherwise the executors clear the
  // stop (robot_recovery.hpp). Both outcomes are world events; a run the stop interrupted
  // is counted as recovered, so the engine's attempt gate lets the skill run again.
  CommandResult command(const RecoverRobot&, double t) {
    RecoveryOutcome outcome;
    if (auto violation = safety_violation()) {
      outcome = recovery_refused("safety", "recovery refused by safety rule " + *violation);
    } else if (dispatcher->busy()) {
      outcome = recovery_refused("robot_busy", "the robot is running '" + dispatcher->current()->skill +
                                                   "', so it is not stopped: nothing to recover");
    } else {
      std::vector<plugin::SkillExecutorInstance*> executors;
      for (auto& e : plugins.skill_executors) executors.push_back(e.get());
      outcome = recover_robot(executors);
    }
    nlohmann::json patch = {{"events", nlohmann::json::array({outcome.event})}};
    for (const InterruptedRun& interrupted : outcome.interrupted) {
      for (const SkillRun& run : dispatcher->finished()) {
        if (run.executor != interrupted.executor || run.run != interrupted.run || run.state != AURA_RUN_FAILED) continue;
        patch["extensions"]["skills"][run.skill] = recovered_entry(run);
        spdlog::info("skill '{}': its run {} ended by the safety stop no longer counts as an attempt", run.skill, run.run);
      }
    }
    // Queued for this cycle's commit, so the engine's next decision sees the event.
    services.submit_from(kRuntimeSource, t, std::move(patch));
    return outcome.result;
  }

  // extensions.skills.<id> with one more "recovered" run, also under the instance of the
  // run's arguments (the caller's, which the run's merged parameters contain).
  nlohmann::json recovered_entry(const SkillRun& run) {
    nlohmann::json& entry = skill_status[run.skill];
    entry["recovered"] = entry.value("recovered", 0) + 1;
    if (!entry.contains("instances") || !entry["instances"].is_array()) return entry;
    for (auto& instance : entry["instances"]) {
      bool same = instance["parameters"].is_object();
      for (const auto& [key, value] : instance["parameters"].items())
        same = same && run.parameters.contains(key) && run.parameters[key] == value;
      if (!same) continue;
      instance["recovered"] = instance.value("recovered", 0) + 1;
      break;
    }
    return entry;
  }

  void run_commands(double t) {
    for (auto& pending : control.take()) {
      CommandResult result;
      try {
        result = std::visit([&](const auto& c) { return command(c, t); }, pending.command);
      } catch (const std::exception& e) {
        result = {false, "error", e.what()};
      }
      pending.promise.set_value(std::move(result));
    }
  }

  void publish_status(double t, bool force = false) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now < next_status) return;
    next_status = now + std::chrono::milliseconds(50);
    nlohmann::json monitors = nlohmann::json::object();
    for (const auto& runner : runners) monitors[runner->name()] = runner->status_json();
    nlohmann::json robot = {{"busy", dispatcher->busy()}};
    if (const auto& run = dispatcher->current()) {
      robot["skill"] = run->skill;
      robot["run"] = run->run;
      robot["started"] = run->start_t;
      robot["progress"] = run->progress;
      robot["parameters"] = run->parameters;
    }
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& run : dispatcher->finished())
      runs.push_back({{"skill", run.skill}, {"start", run.start_t}, {"end", run.end_t}, {"state", run_state_name(run.state)}});
    control.publish_status({{"t", t},
                            {"cycle", world.cycle()},
                            {"monitors", monitors},
                            {"robot", robot},
                            {"runs", runs},
                            {"decisions", nlohmann::json(recent_decisions)},
                            {"decisions_total", decision_ticks}});
  }

  void record(const nlohmann::json& row) {
    ++decision_ticks;
    ++decisions_by_type[row["decision"].get<std::string>()];
    world.record_decision(row);
    outputs.decision(row);
    print_decision(row);
    recent_decisions.push_back(row);
    if (recent_decisions.size() > 200) recent_decisions.pop_front();
  }

  // Parses and checks an engine answer; a malformed one becomes WAIT with the reason.
  nlohmann::json decision_row(const std::string& text, double t) {
    nlohmann::json d;
    std::string problem;
    try {
      d = nlohmann::json::parse(text);
      if (!d.is_object()) problem = "the decision is not a JSON object";
      else if (!d.contains("type") || !d["type"].is_string() || !known_decision_type(d["type"]))
        problem = "the decision has no valid \"type\"";
      else if (d["type"] == "EXECUTE_ACTION" && !(d.contains("action") && d["action"].is_string()))
        problem = "EXECUTE_ACTION without an \"action\" string";
    } catch (const std::exception& e) {
      problem = std::string("the decision is not JSON: ") + e.what();
    }
    nlohmann::json row = {{"t", t}, {"cycle", world.cycle()}};
    if (!problem.empty()) {
      spdlog::error("decision engine: {}; treated as WAIT", problem);
      row.update({{"decision", "WAIT"}, {"action", nullptr}, {"target", nullptr}, {"confidence", 0.0},
                  {"trace", nlohmann::json::array({"runtime: " + problem})}});
      return row;
    }
    // The decision as the engine returned it (engines keep state in it, e.g. timers),
    // with "type" named "decision" as in the decision log.
    for (const auto& [key, value] : d.items())
      if (key != "type" && key != "t" && key != "cycle") row[key] = value;
    row["decision"] = d["type"];
    for (const char* field : {"action", "target"})
      if (!row.contains(field)) row[field] = nullptr;
    if (!row.contains("confidence")) row["confidence"] = 1.0;
    if (!row.contains("trace")) row["trace"] = nlohmann::json::array();
    return row;
  }

  // Why the engine runs now, and the evidence behind it: among the fields the digest reads,
  // the change received first of those applied in this cycle (deterministic: no wall time).
  nlohmann::json decision_cause(const std::string& trigger) const {
    nlohmann::json cause = {{"trigger", trigger}};
    const world::Provenance* first = nullptr;
    world::FieldId first_id = 0;
    for (world::FieldId id : world.digest_fields()) {
      const world::Provenance& p = world.provenance(id);
      if (p.source.empty() || p.applied_cycle != world.cycle()) continue;
      if (!first || p.received_ns < first->received_ns) {
        first = &p;
        first_id = id;
      }
    }
    if (first) cause.update(cause_json({world.fields()[first_id].path, *first}));
    return cause;
  }

  void decide(double t, const std::string& trigger) {
    if (!plugins.decision_engine) return;
    std::string answer;
    try {
      answer = plugins.decision_engine->decide(services.read_world());
    } catch (const std::exception& e) {
      answer = std::string("{\"error\": ") + nlohmann::json(e.what()).dump() + "}";
    }
    nlohmann::json row = decision_row(answer, t);
    row["cause"] = decision_cause(trigger);
    last_decide_t = t;
    record(row);
    world.mark_decided();
    act(row, t);
    world.publish();
  }

  RobotObservation robot_observation(double t) const {
    RobotObservation o;
    o.t = t;
    if (const auto& run = dispatcher->current()) {
      o.run = run->run;
      o.skill = run->skill;
      o.parameters = run->parameters;
      o.start_t = run->start_t;
    }
    if (!dispatcher->finished().empty()) o.last_state = run_state_name(dispatcher->finished().back().state);
    return o;
  }

  void write_snapshot(double t) {
    if (!options.out_dir) return;
    if (options.snapshot_every_s > 0 && t - last_snapshot_t < options.snapshot_every_s - 1e-9) return;
    last_snapshot_t = t;
    outputs.snapshot(world.to_json());
  }

  void progress(double t, std::chrono::steady_clock::time_point& next) {
    if (!options.progress || options.clock == ClockMode::live) return;
    const auto now = std::chrono::steady_clock::now();
    if (now < next) return;
    next = now + std::chrono::seconds(2);
    const auto duration = source->info().duration_s;
    std::fprintf(stderr, "[aura] t=%.1f%s s  cycle %llu  decisions %llu  skills %zu\n", t,
                 duration ? (" / " + std::to_string(static_cast<int>(*duration))).c_str() : "",
                 static_cast<unsigned long long>(world.cycle()),
                 static_cast<unsigned long long>(decision_ticks), dispatcher->finished().size());
  }

  // watchdog_s (default 0.5 s live, off offline) plus one frame period: a healthy cycle
  // may sleep that long waiting for its next frame.
  double watchdog_deadline_s() const {
    const double w = task.profile.workflow.loop.watchdog_s.value_or(options.clock == ClockMode::live ? 0.5 : 0.0);
    const double fps = source->info().fps;
    return w > 0 && fps > 0 ? w + 1.0 / fps : w;
  }

  RunResult run() {
    for (auto& monitor : plugins.monitors) monitor->start();
    watchdog_s = watchdog_deadline_s();
    watchdog = std::make_unique<CycleWatchdog>(
        watchdog_s, estop, [this] { return describe_stall(); }, [this] {
          if (stop_requested()) stop_for_signal();
        });
    RunResult result;
    const long max_cycles = options.max_cycles > 0 ? options.max_cycles : task.profile.workflow.loop.max_cycles;
    auto next_progress = std::chrono::steady_clock::now();
    std::uint64_t cycle = 0;
    while (true) {
      if (stop_requested()) {
        stop_for_signal();
        result.stopped_by = "signal";
        break;
      }
      if (max_cycles > 0 && cycle >= static_cast<std::uint64_t>(max_cycles)) {
        result.stopped_by = "max_cycles";
        break;
      }
      std::optional<FrameSet> frames;
      try {
        frames = source->next();
      } catch (const std::exception& e) {
        result.stopped_by = "error";
        result.error = e.what();
        break;
      }
      if (!frames) {
        result.stopped_by = "source_end";
        break;
      }
      if (!pace(*frames)) continue;
      const auto cycle_start = std::chrono::steady_clock::now();
      clock.set_media_ns(frames->t_ns);
      const double t = options.clock == ClockMode::live && source->info().live ? clock.now_s()
                                                                                : static_cast<double>(frames->t_ns) * 1e-9;
      last_t = t;
      ++cycle;
      for (const auto& f : frames->frames) {
        if (f.stream != "workspace") continue;
        world::Frame meta;
        meta.index = f.sequence;
        meta.t = t;
        meta.width = f.image.cols;
        meta.height = f.image.rows;
        meta.source = source->info().kind;
        meta.payload = std::make_shared<const cv::Mat>(f.image);
        control.publish_frame(meta);
        world.push_frame(std::move(meta));
      }
      run_commands(t);
      deliver_events(*frames, t);
      run_monitors(*frames, t);
      release_deferred(t);
      const bool run_ended = poll_skill(t);
      for (const auto& record : services.take_evidence_log()) {
        outputs.evidence(record.to_json());
      }
      const world::CycleReport report = world.commit_cycle(cycle, t);
      for (const auto& runner : runners) {
        const auto health = runner->health();
        if (health.degraded && runner->schedule().fatal_when_degraded) {
          world.set_error("monitor '" + runner->name() + "' is degraded: " + health.last_error);
        }
      }
      if (watchdog) watchdog->beat();
      record_stops(t);
      const bool aborted = enforce_safety(t);
      const bool timer_due = t - last_decide_t >= options.decide_every_s - 1e-9;
      const char* trigger = world.changed_since_decision() ? "digest"
                            : !world.cycle_events().empty() ? "event"
                            : run_ended                     ? "run_end"
                            : timer_due                     ? "timer"
                                                            : nullptr;
      if (trigger && !aborted) decide(t, trigger);
      (void)report;
      source->observe(robot_observation(t));
      write_snapshot(t);
      publish_status(t);
      cycle_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - cycle_start).count());
      progress(t, next_progress);
      if (!world.error().empty()) {
        result.stopped_by = "error";
        result.error = world.error();
        break;
      }
      if (world.complete() && !dispatcher->busy()) {
        result.stopped_by = "terminal";
        break;
      }
    }
    finish(result, cycle);
    return result;
  }

  void finish(RunResult& result, std::uint64_t cycles) {
    // The robot first: nothing below (joining background calls, stopping monitors) may
    // keep it moving.
    if (auto cancelled = dispatcher->cancel(last_t, "run ended")) finish_run(*cancelled, last_t);
    record_stops(last_t);
    watchdog.reset();  // no cycle commits from here on
    control.set_stop_handler({});
    if (any_hung()) {
      // A call that never returned holds a worker and its instance's lock: neither the pool
      // nor that instance can be joined or stopped. Both are left behind (Runtime's
      // destructor keeps the whole state alive for them).
      spdlog::warn("a monitor call is still in flight; its worker and instance are left running");
    } else {
      pool->join();  // background monitors finish their current call
    }
    for (auto& monitor : plugins.monitors) {
      if (std::any_of(runners.begin(), runners.end(),
                      [&](const auto& r) { return hung(*r) && r->name() == monitor->name(); }))
        continue;
      try {
        monitor->stop();
      } catch (const std::exception& e) {
        spdlog::warn("stopping monitor '{}': {}", monitor->name(), e.what());
      }
    }
    for (const auto& record : services.take_evidence_log()) {
      outputs.evidence(record.to_json());
    }
    for (const auto& r : runners)
      if (hung(*r)) result.hung_monitors.push_back(r->name());
    publish_status(last_t, true);
    for (auto& pending : control.take()) pending.promise.set_value({false, "stopped", "the run has ended"});
    if (options.out_dir && cycles > 0 && last_snapshot_t < last_t) outputs.snapshot(world.to_json());
    result.cycles = cycles;
    result.annotations = source->info().annotations;
    result.ground_truth = source->ground_truth();
    const double fps = source->info().fps;
    const double duration = source->info().duration_s.value_or(last_t + (fps > 0 ? 1.0 / fps : 0.0));
    nlohmann::json events = nlohmann::json::array();
    for (const auto& run : dispatcher->finished()) {
      const double start = std::clamp(run.start_t, 0.0, duration);
      const double end = std::clamp(run.end_t, 0.0, duration);
      if (end <= start) continue;
      nlohmann::json event = {{"skill", run.skill}, {"start", start}, {"end", end}};
      if (auto arguments = chosen_arguments(run); !arguments.empty()) event["parameters"] = std::move(arguments);
      events.push_back(std::move(event));
    }
    outputs.write_json("predicted_track.json", {{"duration", duration}, {"events", events}});
    result.summary = summary(result, duration);
    outputs.write_json("summary.json", result.summary);
    outputs.flush();
  }

  // The arguments the caller chose for the run (a template's item, destination, ...): the
  // part of an intervention's identity the evaluation matches on beyond the skill id.
  // Arguments the skill binds itself (an instance's item) are already in its id and stay
  // out unless the caller overrode them. {} when nothing was chosen.
  nlohmann::json chosen_arguments(const SkillRun& run) const {
    nlohmann::json out = nlohmann::json::object();
    const task::Skill* skill = task.find_skill(run.skill);
    if (!skill || !run.parameters.is_object()) return out;
    for (const auto& [key, value] : run.parameters.items()) {
      if (!skill->parameter_kinds.contains(key)) continue;
      const auto bound = skill->parameters.find(key);
      if (bound == skill->parameters.end() || task::to_json(bound->second) != value) out[key] = value;
    }
    return out;
  }

  nlohmann::json summary(const RunResult& result, double duration) {
    nlohmann::json monitors = nlohmann::json::object();
    nlohmann::json timing_monitors = nlohmann::json::object();
    std::vector<std::string> degraded;
    for (const auto& runner : runners) {
      const auto h = runner->health();
      monitors[runner->name()] = {{"calls", h.calls},
                                  {"skipped_rate", h.skipped_rate},
                                  {"skipped_gate", h.skipped_gate},
                                  {"dropped_busy", h.dropped_busy},
                                  {"failures", h.failures},
                                  {"degraded", h.degraded},
                                  {"slow", runner->schedule().slow},
                                  {"last_error", h.last_error}};
      timing_monitors[runner->name()] = {{"latency_ms", latency_summary(h.latencies_ms)}, {"stale", h.stale}};
      if (h.degraded) degraded.push_back(runner->name());
    }
    nlohmann::json skills = nlohmann::json::array();
    for (const auto& run : dispatcher->finished()) {
      nlohmann::json entry = {{"skill", run.skill}, {"start", run.start_t}, {"end", run.end_t},
                              {"state", run_state_name(run.state)}, {"message", run.message}};
      if (auto arguments = chosen_arguments(run); !arguments.empty()) entry["parameters"] = std::move(arguments);
      skills.push_back(std::move(entry));
    }
    nlohmann::json sources = nlohmann::json::object();
    for (const auto& [name, s] : world.source_stats()) {
      sources[name] = {{"submitted", s.submitted}, {"applied", s.applied},
                       {"partially_applied", s.partially_applied}, {"rejected", s.rejected},
                       {"last_rejection", s.last_rejection}};
    }
    return {
        {"task", task.name},
        {"source", {{"kind", source->info().kind}, {"location", source->info().location}, {"fps", source->info().fps}}},
        {"clock", to_string(options.clock)},
        {"cycles", result.cycles},
        {"media_duration_s", duration},
        {"stopped_by", result.stopped_by},
        {"hung_monitors", result.hung_monitors},
        {"error", result.error},
        {"complete", world.complete()},
        {"decisions", {{"ticks", decision_ticks}, {"by_type", decisions_by_type}}},
        {"skills", skills},
        {"monitors", monitors},
        {"degraded_monitors", degraded},
        {"evidence_sources", sources},
        {"safety", safety_summary()},
        {"timing",
         {{"wall_s", std::chrono::duration<double>(clock.wall_elapsed()).count()},
          {"cycle_us", {{"p50", percentile(cycle_us, 50)}, {"p99", percentile(cycle_us, 99)},
                        {"max", cycle_us.empty() ? 0.0 : *std::max_element(cycle_us.begin(), cycle_us.end())}}},
          {"monitors", timing_monitors},
          {"safety", {{"stop_latency_ms", median_max(stop_latency_ms)}, {"each_ms", stop_latency_ms}}}}},
    };
  }
};

Runtime::Runtime(const task::Task& task, RunOptions options, plugin::Registry& registry)
    : state_(std::make_unique<State>(task, std::move(options), registry)) {}

Runtime::~Runtime() {
  if (state_ && state_->any_hung()) {
    // A monitor call never returned: it may still touch the services, the world model or
    // its instance. Nothing it can reach is freed; the process exit reclaims it.
    spdlog::warn("runtime: a monitor call never returned; its state is kept until the process exits");
    static auto* const kept = new std::vector<std::unique_ptr<State>>();  // never destroyed, still reachable
    kept->push_back(std::move(state_));
  }
}

void Runtime::set_model_chat(ModelChatFn fn) { state_->services.set_model_chat(std::move(fn)); }

RunResult Runtime::run() { return state_->run(); }

RuntimeControl& Runtime::control() { return state_->control; }

const world::WorldModel& Runtime::world() const { return state_->world; }

const SourceInfo& Runtime::source_info() const { return state_->source->info(); }

}  // namespace aura::runtime
