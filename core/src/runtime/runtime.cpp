#include "aura/runtime/runtime.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>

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
#include "conversation.hpp"
#include "decision_pipeline.hpp"
#include "isolation_watch.hpp"
#include "monitor_scheduler.hpp"
#include "robot_control.hpp"
#include "run_report.hpp"
#include "skill_ledger.hpp"
#include "teleop_control.hpp"

namespace aura::runtime {

namespace {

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

}  // namespace

const char* to_string(ClockMode mode) {
  switch (mode) {
    case ClockMode::live: return "live";
    case ClockMode::offline_blocking: return "blocking";
    case ClockMode::offline_latency: return "latency";
  }
  return "?";
}

// The run's parts, in construction order: the services before the plugins that reference
// them, the ledger, scheduler, pipeline and report after everything they use (so they are
// destroyed first: the monitor pool is joined before the plugins go).
struct Runtime::State {
  const task::Task& task;
  RunOptions options;
  std::unique_ptr<FrameSource> source;
  RunClock clock;
  world::WorldModel world;
  RuntimeServices services;
  RunOutputs outputs;  // before the plugins: a run that cannot start still has its --out files
  plugin::TaskPlugins plugins;
  EmergencyStop estop;  // before the dispatcher, which arms it, and the watchdog
  SkillDispatcher dispatcher;
  RobotControl robot_control;  // the External Control API's moves and teach-in
  TeleopControl teleop;        // teleoperation and its labeled interventions
  IsolationWatch isolation;    // isolated executors and engine: their faults
  RuntimeControl control;
  SafetyGuard guard;
  SafetyLog safety;
  SkillLedger ledger;
  MonitorScheduler scheduler;
  DecisionPipeline decisions;
  Conversation conversation;  // the voice and the dialogue (after the scheduler and the pipeline it uses)
  RunReport report;
  std::unique_ptr<CycleWatchdog> watchdog;  // during run() only
  std::atomic<bool> signal_stop_sent{false};
  double last_t = 0.0;

  State(const task::Task& t, RunOptions o, plugin::Registry& registry)
      : task(t),
        options(std::move(o)),
        source(open_source(options.source, SourceOptions{.task = &t})),
        clock(options.clock == ClockMode::live),
        world(world::world_spec_from_task(task)),
        services(world, clock, read_task_json(task, options.overrides), read_run_json(task, options, source->info())),
        outputs(options.out_dir),
        plugins(all_loaded(plugin::instantiate_task_plugins(task.profile.workflow,
                                                            task.files.profile.string(), registry, services))),
        dispatcher(task, executors(), estop),
        robot_control(executors(), options.clock == ClockMode::live),
        teleop(task, executors(), world, outputs),
        isolation(executors(), plugins.decision_engine.get()),
        guard(task),
        ledger(task, world, outputs),
        scheduler(task, options, plugins, services, world, *source, clock, [this] { stop_for_signal(); }),
        decisions(task, options, plugins.decision_engine.get(), services, world, outputs, dispatcher, ledger, guard,
                  safety),
        conversation(task, options, world, outputs, scheduler, decisions, control),
        report(task, options, *source, world, clock, outputs, control, dispatcher, scheduler, decisions, safety,
               services) {
    configure_outputs();
    report.set_isolation_watch(isolation);
    decisions.set_after_act([this](const decision::Decision& d, double t) { conversation.after_act(d, t); });
    outputs.set_tap(options.tap.get());
    control.set_stop_handler([this](const std::string& origin, const std::string& reason) {
      robot_control.latch(origin, reason);
      const StopSent sent = estop.trigger(origin, reason);
      if (!sent.error.empty()) return CommandResult{false, "error", "the stop failed: " + sent.error};
      return CommandResult{true, "ok", sent.skill.empty() ? "the robot was idle" : "stopped '" + sent.skill + "'"};
    });
    control.set_teleop_handler([this](const TeleopMotion& motion) { return teleop.input(motion); });
  }

  // The outputs' cadence and cap and the monitors' evidence rates (workflow_config); runs
  // before the run.
  void configure_outputs() {
    const task::OutputsConfig& config = task.profile.workflow.outputs;
    outputs.set_sync_period(std::chrono::milliseconds(static_cast<long>(config.sync_every_s * 1000.0)));
    outputs.set_evidence_max_bytes(static_cast<std::uint64_t>(config.evidence_max_mb * 1024.0 * 1024.0));
    for (const auto& use : task.profile.workflow.monitors)
      if (use.enabled) services.limit_evidence_rate(use.name, use.max_evidence_hz);
  }

  static plugin::TaskPlugins all_loaded(plugin::TaskPlugins plugins) {
    if (plugins.ok()) return plugins;
    std::string message = "the task's plugins could not all be loaded:";
    for (const auto& e : plugins.errors) message += "\n  " + e;
    throw std::runtime_error(message);
  }

  std::vector<plugin::SkillExecutorInstance*> executors() {
    std::vector<plugin::SkillExecutorInstance*> out;
    for (auto& e : plugins.skill_executors) out.push_back(e.get());
    return out;
  }

  // A stop signal stops the robot once, from whichever thread sees it first (the cycle or
  // the watchdog).
  bool stop_requested() const { return options.stop && options.stop->requested(); }

  void stop_for_signal() {
    if (!signal_stop_sent.exchange(true)) estop.trigger("signal", "a stop signal (SIGINT/SIGTERM) ends the run");
  }

  bool any_hung() const { return scheduler.any_hung(); }

  // watchdog_s (default 0.5 s live, off offline) plus one frame period: a healthy cycle
  // may sleep that long waiting for its next frame.
  double watchdog_deadline_s() const {
    const double w = task.profile.workflow.loop.watchdog_s.value_or(options.clock == ClockMode::live ? 0.5 : 0.0);
    const double fps = source->info().fps;
    return w > 0 && fps > 0 ? w + 1.0 / fps : w;
  }

  RunResult run() {
    for (auto& monitor : plugins.monitors) monitor->start();
    safety.watchdog_s = watchdog_deadline_s();
    watchdog = std::make_unique<CycleWatchdog>(
        safety.watchdog_s, estop, [this] { return scheduler.describe_stall(); }, [this] {
          if (stop_requested()) stop_for_signal();
        });
    RunResult result;
    const long max_cycles = options.max_cycles > 0 ? options.max_cycles : task.profile.workflow.loop.max_cycles;
    std::uint64_t cycles = 0;
    while (true) {
      if (stop_requested()) {
        stop_for_signal();
        result.stopped_by = "signal";
        result.signal = options.stop->signal();
        break;
      }
      if (max_cycles > 0 && cycles >= static_cast<std::uint64_t>(max_cycles)) {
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
      if (options.tap) options.tap->frames(*frames, static_cast<double>(frames->t_ns) * 1e-9);
      try {
        if (!scheduler.pace(*frames)) continue;
        if (!cycle(*frames, ++cycles, result)) break;
      } catch (const std::exception& e) {
        // Whatever ends the run (a twin robot refusing a program, for one), its outputs
        // are finalized below.
        result.stopped_by = "error";
        result.error = e.what();
        break;
      }
    }
    finish(result, cycles);
    return result;
  }

  void push_frames(const FrameSet& frames, double t) {
    for (const auto& f : frames.frames) {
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
  }

  // Cycle number `n` on `frames`; false when the run ends after it (why: in `result`).
  bool cycle(const FrameSet& frames, std::uint64_t n, RunResult& result) {
    const auto cycle_start = std::chrono::steady_clock::now();
    clock.set_media_ns(frames.t_ns);
    const double t = options.clock == ClockMode::live && source->info().live ? clock.now_s()
                                                                              : static_cast<double>(frames.t_ns) * 1e-9;
    last_t = t;
    push_frames(frames, t);
    run_commands(t);
    conversation.cycle(t);
    scheduler.deliver_events(frames, t);
    scheduler.run_monitors(frames, t);
    scheduler.release_deferred(t);
    services.take_finished_runs();  // status() is the truth; the report only says "poll now"
    const std::optional<SkillRun> done = dispatcher.poll(t);
    if (done) ledger.finished(*done, t);
    watch_isolation(t, done);
    robot_control.tick(t, !dispatcher.busy());
    for (const auto& record : services.take_evidence_log()) outputs.evidence(record.to_json());
    world.commit_cycle(n, t);
    for (const std::string& why : scheduler.check_degraded()) estop.trigger("monitor", why);
    hold_for_monitors(t);
    if (watchdog) watchdog->beat();
    record_stops(t);
    const bool aborted = decisions.enforce_safety(t);
    const bool timer_due = t - decisions.last_decide_t() >= options.decide_every_s - 1e-9;
    const char* trigger = world.changed_since_decision() ? "digest"
                          : !world.cycle_events().empty() ? "event"
                          : done                          ? "run_end"
                          : timer_due                     ? "timer"
                                                          : nullptr;
    if (trigger && !aborted) decisions.decide(t, trigger);
    teleop.sync(dispatcher, t);
    source->observe(robot_observation(t));
    report.write_snapshot(t);
    report.publish_status(t);
    report.cycle_time(std::chrono::steady_clock::now() - cycle_start);
    report.progress(t);
    report.checkpoint(n, t);
    if (!world.error().empty()) {
      result.stopped_by = "error";
      result.error = world.error();
      return false;
    }
    if (world.complete() && !dispatcher.busy()) {
      result.stopped_by = "terminal";
      return false;
    }
    return true;
  }

  // The stop sent when a safety-critical monitor degrades is not undone by the next
  // decision: while any such monitor is degraded no motion starts (the engine's skills,
  // operator triggers, robot commands, recoveries). Each hold is a line in summary.json
  // safety.holds, with until_t null while it lasts.
  void hold_for_monitors(double t) {
    const std::optional<std::string>& hold = scheduler.safety_hold();
    if (hold == decisions.monitor_hold()) return;  // the common case: nothing copied
    if (decisions.monitor_hold()) {
      safety.holds.back()["until_t"] = t;
      spdlog::info("robot released: {} no longer", *decisions.monitor_hold());
    }
    if (hold) {
      safety.holds.push_back({{"reason", *hold}, {"t", t}, {"cycle", world.cycle()}, {"until_t", nullptr}});
      spdlog::warn("robot held: {}; no motion starts until it recovers", *hold);
    }
    decisions.set_monitor_hold(hold);
  }

  RobotObservation robot_observation(double t) const {
    RobotObservation o;
    o.t = t;
    if (const auto& run = dispatcher.current(); run && !run->operator_motion) {  // the twin knows skills only
      o.run = run->run;
      o.skill = run->skill;
      o.parameters = run->parameters;
      o.start_t = run->start_t;
    }
    if (!dispatcher.finished().empty()) o.last_state = run_state_name(dispatcher.finished().back().state);
    return o;
  }

  // Faults of the isolated executors and engine since the last cycle, each a plugin_fault
  // event. An executor's process held the arm: its end stopped it (the twin with it, a UR
  // controller by its heartbeat watchdog), so it is a stop, latched like any other, with
  // the run it ended (`done`, failed by its status call) as its skill.
  void watch_isolation(double t, const std::optional<SkillRun>& done) {
    if (isolation.empty()) return;
    for (const IsolationFault& f : isolation.take_faults()) {
      nlohmann::json events = nlohmann::json::array(
          {{{"type", "plugin_fault"}, {"instance", f.instance}, {"kind", task::to_string(f.kind)}, {"reason", f.reason}}});
      if (f.kind == task::Kind::skill_executor) {
        const std::string reason = "skill executor '" + f.instance + "' faulted: " + f.reason;
        const nlohmann::json skill = done && done->executor == f.instance ? nlohmann::json(done->skill) : nlohmann::json();
        robot_control.latch("isolation", reason);
        events.push_back({{"type", "robot_stop"}, {"origin", "isolation"}, {"reason", reason}, {"skill", skill}, {"error", ""}});
        safety.stops.push_back({{"origin", "isolation"}, {"reason", reason}, {"t", t}, {"cycle", world.cycle()},
                                {"skill", skill}, {"error", ""}});
      }
      apply_runtime_patch(world, outputs, {{"events", std::move(events)}}, t);
    }
  }

  // Stops sent from other threads (an operator, the watchdog, a signal) since the last
  // cycle: each becomes a robot_stop event in the world model and a line in the summary;
  // the cancelled run itself is recorded by the next poll.
  void record_stops(double t) {
    for (const StopSent& sent : estop.take_sent()) {
      robot_control.latch(sent.origin, sent.reason);
      apply_runtime_patch(world, outputs,
                          {{"events", nlohmann::json::array({{{"type", "robot_stop"},
                                                              {"origin", sent.origin},
                                                              {"reason", sent.reason},
                                                              {"skill", sent.skill},
                                                              {"error", sent.error}}})}},
                          t);
      safety.stops.push_back({{"origin", sent.origin}, {"reason", sent.reason}, {"t", t}, {"cycle", world.cycle()},
                              {"skill", sent.skill.empty() ? nlohmann::json() : nlohmann::json(sent.skill)},
                              {"error", sent.error}});
    }
  }

  void finish(RunResult& result, std::uint64_t cycles) {
    // The robot first: nothing below (joining background calls, stopping monitors) may
    // keep it moving.
    if (auto cancelled = dispatcher.cancel(last_t, "run ended")) ledger.finished(*cancelled, last_t);
    control.set_teleop_handler({});
    teleop.sync(dispatcher, last_t);
    teleop.finish(last_t);
    report.set_teleop(teleop.summary());
    record_stops(last_t);
    watch_isolation(last_t, std::nullopt);
    watchdog.reset();  // no cycle commits from here on
    conversation.finish(last_t);  // what the voice still says (it may take a few seconds)
    control.set_stop_handler({});
    scheduler.stop();
    for (const auto& record : services.take_evidence_log()) outputs.evidence(record.to_json());
    count_after_last_commit();
    result.hung_monitors = scheduler.hung_monitors();
    report.publish_status(last_t, true);
    for (auto& pending : control.take()) pending.promise.set_value({false, "stopped", "the run has ended"});
    result.cycles = cycles;
    report.finish(result, last_t);
    outputs.set_tap(nullptr);
    if (options.tap) options.tap->finished(result);
  }

  // Evidence no commit will fold: queued in the world model since the last commit, and
  // held back (latency mode) past the last cycle. Counted in summary.json's "evidence".
  void count_after_last_commit() {
    std::map<std::string, std::uint64_t> late;
    for (const auto& [source_name, n] : world.queued_by_source()) late[source_name] += n;
    for (const auto& held : scheduler.take_deferred()) ++late[held.record.source];
    std::uint64_t total = 0;
    for (const auto& [source_name, n] : late) total += n;
    if (total > 0)
      spdlog::info("{} evidence patch(es) came after the last commit and were not applied (summary.json: "
                   "evidence.after_last_commit)", total);
    report.set_after_last_commit(std::move(late));
  }

  // ---- commands from outside (RuntimeControl) ------------------------------------------

  CommandResult command(const ExecuteSkill& c, double t) { return decisions.execute(c, t); }
  CommandResult command(const Utterance& c, double t) { return scheduler.utterance(c, t); }
  CommandResult command(const SetMonitorEnabled& c, double) { return scheduler.set_enabled(c); }
  CommandResult command(const RobotCommand& c, double t) {
    return robot_control.carry_out(c, t, dispatcher, ledger, motion_refusal());
  }

  CommandResult command(const Teleop& c, double t) {
    CommandResult result = teleop.carry_out(c, t, dispatcher, ledger, motion_refusal(), robot_control.latched());
    report.set_teleop(teleop.summary());
    return result;
  }

  // Why no motion may start now: a safety rule that holds, else a safety-critical monitor
  // that is degraded.
  std::optional<std::string> motion_refusal() const {
    if (auto violation = decisions.safety_violation()) return "safety rule " + *violation + " holds";
    if (const auto& hold = decisions.monitor_hold()) return *hold + "; no motion starts until it recovers";
    return std::nullopt;
  }

  CommandResult command(const StopRobot&, double t) {
    if (auto cancelled = dispatcher.cancel(t, "stopped by the operator")) {
      ledger.finished(*cancelled, t);
      return {true, "ok", "stopped '" + cancelled->skill + "'"};
    }
    return {true, "ok", "the robot was idle"};
  }

  // Refused while a safety rule holds or a skill runs; otherwise the executors clear the
  // stop (robot_recovery.hpp). Both outcomes are world events; a run the stop interrupted
  // is counted as recovered, so the engine's attempt gate lets the skill run again.
  CommandResult command(const RecoverRobot&, double t) {
    RecoveryOutcome outcome;
    if (auto violation = decisions.safety_violation()) {
      outcome = recovery_refused("safety", "recovery refused by safety rule " + *violation);
    } else if (const auto& hold = decisions.monitor_hold()) {
      outcome = recovery_refused("safety", "recovery refused: " + *hold + "; no motion starts until it recovers");
    } else if (dispatcher.busy()) {
      outcome = recovery_refused("robot_busy", "the robot is running '" + dispatcher.current()->skill +
                                                   "', so it is not stopped: nothing to recover");
    } else {
      outcome = recover_robot(executors());
    }
    nlohmann::json patch = {{"events", nlohmann::json::array({outcome.event})}};
    for (const InterruptedRun& interrupted : outcome.interrupted) {
      for (const SkillRun& run : dispatcher.finished()) {
        if (run.executor != interrupted.executor || run.run != interrupted.run || run.state != AURA_RUN_FAILED) continue;
        patch["extensions"]["skills"][run.skill] = ledger.recovered_entry(run);
        spdlog::info("skill '{}': its run {} ended by the safety stop no longer counts as an attempt", run.skill, run.run);
      }
    }
    // Queued for this cycle's commit, so the engine's next decision sees the event.
    services.submit_from(kRuntimeSource, t, std::move(patch));
    if (outcome.result.ok) robot_control.release();  // robot commands may move again
    return outcome.result;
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
};

namespace {

// A run that could not start still leaves its record: summary.json says why (and the empty
// JSONL files exist), so a script reading the output directory finds an answer.
void write_unstarted_summary(const task::Task& task, const RunOptions& options, const std::string& error) {
  if (!options.out_dir) return;
  try {
    RunOutputs outputs(options.out_dir);
    outputs.write_json("summary.json", {{"task", task.name},
                                        {"final", true},
                                        {"started", false},
                                        {"cycles", 0},
                                        {"stopped_by", "error"},
                                        {"error", error},
                                        {"complete", false}});
  } catch (const std::exception& e) {
    spdlog::error("summary.json of the run that could not start not written: {}", e.what());
  }
}

}  // namespace

Runtime::Runtime(const task::Task& task, RunOptions options, plugin::Registry& registry) {
  try {
    state_ = std::make_unique<State>(task, options, registry);
  } catch (const std::exception& e) {
    write_unstarted_summary(task, options, e.what());
    throw;
  }
}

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
