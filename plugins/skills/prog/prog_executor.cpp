// The "prog" skill executor (paper §3.6, §4.1.1): maps a skill invocation to its .prog
// program, runs it on the robot backend and reports running / succeeded / failed.
//
// Time and determinism: the twin advances only on the host clock (host->now_ns: media time
// offline, wall clock live). Offline (live_thread false, the default) the executor steps the
// twin and the program up to "now" whenever the host calls start, status or cancel, in whole
// control periods, so a run is a pure function of the task, the invocations and the times
// of those calls: bit for bit reproducible. Live (live_thread true) an own thread does the
// same every control period of wall time; the host's calls then only read.
//
// Backend: "sim" (the default: the kinematic twin) or {"ur": {...}} (a real UR controller,
// ur_backend.hpp). While the controller is unreachable the executor refuses start() with
// AURA_BUSY and reports robot.status "unavailable"; connection and safety events become
// world events ("robot_connection_lost", "robot_connected", "robot_safety",
// "robot_safety_cleared") and log lines. During a safety stop start() is refused (AURA_BUSY)
// until an operator clears it.
//
// Motion check (docs/robot.md, "Collision checking"): at load, the task's collision scene is
// built (collision_scene.json and/or the twin's regions) and the named positions checked
// against it and the joint limits (a failure refuses the plugin); every start() checks each
// motion of the program from the arm's joints and gripper as they are then (a closed
// gripper carries the held-object volume), and refuses the skill with the problems --
// program, file:line:column, segment, the two bodies and the clearance -- before the robot
// moves. The scene of a run is the static one plus the objects the world model places then
// (live_motion.hpp); a planned joint move emits a motion_planned event.
//
// Maintenance (maintain, ABI 1.3): {"action": "clear_protective_stop"} clears a protective
// stop of the UR controller through its dashboard server (UrBackend::clear_protective_stop)
// and answers what it did, the resulting safety and robot mode, and the run the stop
// interrupted; {"action": "robot_state"} only reports. The twin has no safety stops: it
// answers that there is nothing to clear. {"action": "teach", "name", "replace"} saves the
// arm's pose under a name (position_store.hpp); every start() reads named_positions.json
// again when it changed, so programs see a taught name at once.
//
// Teleoperation (teleop_session.hpp, docs/teleop.md): an invocation with "teleop": true is a
// run without a program; maintain {"action": "teleop_input", "run", "twist", "deadman",
// "gripper"} steers the arm, {"action": "teleop_end", "run"} ends the run (succeeded),
// cancel() ends it cancelled. A teach-in may come during it.
//
// Separation (config "separation", docs/robot.md): every control period the human keypoints
// of the world model are measured against the arm's capsules (separation_guard.hpp); the
// speed fraction goes to the backend, a protective stop pauses the program (auto_resume) or
// interrupts it (an operator clears it with clear_protective_stop), and every change is a
// world event (separation_speed / separation_stop / separation_resume) with extensions.separation.
//
// Evidence: {"extensions": {"robot": {"joints": [...], "gripper": g, "compliant": b, "moving": b,
// "tcp": pose, "run": id, "program": name, "instruction": text, "line": n, "program_state": s,
// "positions": [names] (when they change),
// "safety_mode" and "robot_mode" (UR backend only)}}} at
// evidence_rate_hz of host time, plus one when a run ends (evidence_rate_hz 0: none).
#include <aura/plugin.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "aura/action/interpreter.hpp"
#include "aura/action/motion_guard.hpp"
#include "aura/action/sim_robot.hpp"
#include "aura/action/task_motion_check.hpp"
#include "aura/action/ur_backend.hpp"
#include "config.hpp"
#include "live_motion.hpp"
#include "maintenance.hpp"
#include "position_store.hpp"
#include "robot_json.hpp"
#include "robot_events.hpp"
#include "separation_guard.hpp"
#include "teleop_session.hpp"
#include "skill_program.hpp"

namespace {

using aura::sdk::Error;
using nlohmann::json;
namespace fs = std::filesystem;
namespace act = aura::action;
using prog::Config;
using prog::kSchema;
using prog::read_config;
using prog::run_state;

class ProgExecutor final : public aura::sdk::SkillExecutor {
 public:
  static constexpr const char* kName = "prog";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "runs skills' .prog robot programs on the simulated UR5 twin or a UR controller";
  static constexpr const char* kConfigSchema = kSchema;

  ProgExecutor(aura::sdk::Host host, std::string_view config_json)
      : SkillExecutor(host), config_(read_config(config_json)), events_(host) {
    const json task = json::parse(host.read_task(), nullptr, false);
    if (task.is_discarded() || !task.is_object()) throw Error(AURA_ERROR, "prog: read_task did not return a JSON object");
    task_dir_ = task.value("task_dir", std::string("."));
    if (task.contains("skills") && task["skills"].is_object()) skills_ = task["skills"].value("skills", json::array());
    try {
      if (!config_.named_positions.empty())
        positions_ = act::NamedPositions::load(fs::path(task_dir_) / config_.named_positions);
      else if (task.contains("named_positions") && !task["named_positions"].is_null())
        positions_ = act::NamedPositions::from_json(task["named_positions"], (fs::path(task_dir_) / "named_positions.json").string());
    } catch (const aura::DiagnosticError& e) {
      throw Error(AURA_INVALID_ARGUMENT, std::string("prog: named positions: ") + e.what());
    }
    // The collision scene every program is checked against before it moves the robot; the
    // named positions are checked against it here, once.
    try {
      act::MotionCheckOptions mo;
      mo.limits = config_.sim.limits;
      mo.speed_scale = config_.speed_scale;
      mo.linear_velocity = config_.sim.linear_velocity;
      mo.plan_by_default = config_.planning.plan_by_default;
      mo.planning = config_.planning.plan;
      motions_ = std::make_unique<act::TaskMotionChecker>(fs::path(task_dir_), positions_, mo);
      if (const auto bad = motions_->check_positions((fs::path(task_dir_) / "named_positions.json").string()); !bad.empty())
        throw aura::DiagnosticError(bad);
      store_.emplace(positions_, fs::path(task_dir_) / (config_.named_positions.empty() ? "named_positions.json" : config_.named_positions),
                     [this](const act::NamedPositions& p, const std::string& file) {
                       return act::check_named_positions(p, motions_->checker(), file, config_.sim.limits);
                     });
    } catch (const aura::DiagnosticError& e) {
      throw Error(AURA_INVALID_ARGUMENT, std::string("prog: collision check: ") + e.what());
    }
    if (!config_.initial_position.empty()) {
      const act::NamedPosition* p = positions_.find(config_.initial_position);
      if (!p || !p->joints)
        throw Error(AURA_INVALID_ARGUMENT, "prog: /initial_position: '" + config_.initial_position +
                                               "' is not a named position with joints");
      config_.sim.initial_joints = *p->joints;
    }
    if (!config_.ur && !config_.sim.limits.contains(config_.sim.initial_joints))
      throw Error(AURA_INVALID_ARGUMENT, "prog: /initial_joints: outside the joint limits");
    if (!config_.event_log.empty()) {
      const fs::path log = fs::path(config_.event_log).is_absolute() ? fs::path(config_.event_log) : fs::path(task_dir_) / config_.event_log;
      event_log_.open(log, std::ios::app);
      if (!event_log_) throw Error(AURA_INVALID_ARGUMENT, "prog: /event_log: cannot open " + log.string());
    }
    if (config_.ur) {
      auto ur = std::make_unique<act::UrBackend>(*config_.ur, host.now_ns());
      ur_ = ur.get();
      robot_ = std::move(ur);
      host.info("prog: UR controller backend at " + config_.ur->host + " (RTDE " + std::to_string(config_.ur->rtde_port) +
                ", secondary " + std::to_string(config_.ur->secondary_port) + ", dashboard " +
                std::to_string(config_.ur->dashboard_port) +
                (config_.ur->gripper ? ", gripper " + std::to_string(config_.ur->gripper_port) : std::string(", no gripper")) + ")");
    } else {
      robot_ = std::make_unique<act::SimulatedUr5>(config_.sim, host.now_ns());
    }
    if (config_.separation) {
      guard_.emplace(prog::read_separation(*config_.separation));
      host.info("prog: speed and separation monitoring on, keypoints from " + guard_->config().keypoints);
    }
    const json run = json::parse(host.read_run().value_or("{}"), nullptr, false);
    live_clock_ = run.is_object() && run.contains("clock") && run["clock"] == "live";
    if (config_.live_thread) worker_ = std::thread([this] { live_loop(); });
  }

  ~ProgExecutor() override {
    {
      std::lock_guard lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
    if (teleop_worker_.joinable()) teleop_worker_.join();
    std::lock_guard lock(mutex_);
    if (teleop_) teleop_->stop(*robot_, "the executor is unloaded");
    if (interpreter_ && !act::is_terminal(interpreter_->state())) {
      interpreter_->stop();
      finish();
    }
  }

  std::string served() const override { return R"({"executors": ["prog"], "skills": "*"})"; }

  std::uint64_t start(std::string_view invocation_json) override {
    std::lock_guard lock(mutex_);
    advance();
    if (interpreter_ && !act::is_terminal(interpreter_->state()))
      throw Error(AURA_BUSY, "prog: run " + std::to_string(current_run_) + " is still running");
    if (teleop_) throw Error(AURA_BUSY, "prog: teleoperation (run " + std::to_string(teleop_->run()) + ") has the arm");
    if (!robot_->state().available)
      throw Error(AURA_BUSY, "prog: the robot is unavailable (" +
                                 (events_.unavailable_reason().empty() ? std::string("not connected to its controller yet") : events_.unavailable_reason()) +
                                 "); nothing is dispatched until it is back");
    if (ur_) {
      const int safety = ur_->last_sample().safety_mode;
      if (safety != 1 && safety != 2)
        throw Error(AURA_BUSY, "prog: the controller is in safety mode " + act::ur_safety_mode_name(safety) +
                                   "; nothing starts until an operator clears it (aura-host: POST /api/robot/recover, or "
                                   "/recover on --stdin)");
    }
    if (guard_ && guard_->latched())
      throw Error(AURA_BUSY, "prog: a separation protective stop holds (" + guard_->describe().dump() +
                                 "); nothing starts until an operator clears it (maintain clear_protective_stop)");
    const json inv = json::parse(invocation_json, nullptr, false);
    if (inv.is_discarded() || !inv.is_object()) throw Error(AURA_INVALID_ARGUMENT, "prog: the invocation is not a JSON object");
    if (!inv.contains("skill") || !inv["skill"].is_string())
      throw Error(AURA_INVALID_ARGUMENT, "prog: invocation /skill: expected the skill id (a string)");
    const std::string skill = inv["skill"].get<std::string>();
    if (inv.value("teleop", false)) return start_teleop(skill);
    json definition = inv.value("skill_definition", json());
    if (!definition.is_object()) {
      const json* found = prog::find_skill_entry(skills_, skill);
      definition = found ? *found : json::object();
    }
    const aura::task::SkillEntry entry = prog::resolve_skill(skills_, skill, definition);
    store_->refresh();  // a name taught or added by hand since the last run

    // Parameters: the skill's (an instance's over its template's), then the invocation's.
    std::map<std::string, std::string> parameters = act::parameters_from_json(entry.parameters());
    if (inv.contains("parameters") && !inv["parameters"].is_null()) {
      if (!inv["parameters"].is_object()) throw Error(AURA_INVALID_ARGUMENT, "prog: invocation /parameters: expected an object");
      for (auto& [k, v] : act::parameters_from_json(inv["parameters"])) parameters[k] = v;
    }

    act::ParseOptions options;
    options.positions = &positions_;
    options.parameters = parameters;
    act::ParseResult parsed;
    if (const auto file = prog::program_file(inv, entry, task_dir_)) {
      parsed = act::load_program(*file, options);
    } else if (const json* inline_program = entry.field("x-inline-program")) {
      const std::string text = prog::inline_program_text(*inline_program, skill);
      parsed = act::parse_program(text, (fs::path(task_dir_) / config_.programs / (skill + ".inline.prog")).string(), options);
    } else {
      throw Error(AURA_INVALID_ARGUMENT, "prog: skill '" + skill +
                                             "' has no program: give it \"program\" in robot_skills.json, or "
                                             "\"x-inline-program\" with the program text");
    }
    if (!parsed.ok()) throw Error(AURA_INVALID_ARGUMENT, "prog: skill '" + skill + "': the program is refused:\n" + aura::join_diagnostics(parsed.diagnostics));

    // Every motion from where the arm is now, with what it holds, against the static scene
    // and the objects the world places now (docs/robot.md, "The live scene").
    const json acts_on = {{"effects", entry.field("effects") ? *entry.field("effects") : json()},
                          {"preconditions", entry.field("preconditions") ? *entry.field("preconditions") : json()}};
    const prog::LiveSceneUse live = prog::use_live_scene(*motions_, json::parse(host().read_world(), nullptr, false), acts_on, parameters);
    scene_ = live.objects.empty() ? motions_->source() : motions_->source() + " + live objects: " + live.objects.describe();
    if (!live.log.empty()) host().info("prog: skill '" + skill + "': " + live.log);
    if (!live.unsized.empty() && live.unsized != unsized_logged_) host().info("prog: " + (unsized_logged_ = live.unsized));
    const act::RobotState& now = robot_->state();
    if (const auto check = motions_->check(*parsed.program, now.joints, now.gripper); !check.diagnostics.empty())
      throw Error(AURA_INVALID_ARGUMENT, "prog: skill '" + skill + "': the motion check refuses the program before the robot moves (scene: " +
                                             scene_ + "):\n" + aura::join_diagnostics(check.diagnostics));
    act::InterpreterOptions io;
    io.speed_scale = config_.speed_scale;
    io.limits = config_.sim.limits;
    io.motion_timeout = {config_.motion_timeout_factor, config_.motion_timeout_margin_s, config_.sim.linear_velocity,
                         config_.sim.linear_acceleration, config_.sim.angular_velocity, config_.sim.gripper_stroke_time_s};
    io.joint_move = planning_guard();
    interpreter_ = std::make_unique<act::Interpreter>(std::move(*parsed.program), *robot_, positions_, io);
    current_run_ = ++last_run_;
    current_skill_ = skill;
    reported_ = false;
    interpreter_->set_event_sink([this](const act::ProgramEvent& e) { log_event(e); });
    host().info("prog: run " + std::to_string(current_run_) + " starts skill '" + skill + "' (" + interpreter_->program().file + ")");
    advance();
    return current_run_;
  }

  aura::sdk::RunStatus status(std::uint64_t run) override {
    std::lock_guard lock(mutex_);
    advance();
    return status_of(run);
  }

  void cancel(std::uint64_t run) override {
    std::lock_guard lock(mutex_);
    advance();
    if (run == current_run_ && interpreter_ && !act::is_terminal(interpreter_->state())) {
      interpreter_->stop();
      finish();
      return;
    }
    if (teleop_ && run == teleop_->run()) return end_teleop(AURA_RUN_CANCELLED, "teleoperation cancelled");
    (void)status_of(run);  // throws NOT_FOUND for an unknown run
  }

  std::string maintain(std::string_view request_json) override {
    std::lock_guard lock(mutex_);
    advance();
    const json request = json::parse(request_json, nullptr, false);
    if (!request.is_object() || !request.contains("action") || !request["action"].is_string())
      throw Error(AURA_INVALID_ARGUMENT,
                  "prog: maintain: expected {\"action\": \"clear_protective_stop\" | \"robot_state\"}, found " +
                      std::string(request_json));
    const std::string action = request["action"].get<std::string>();
    if (action == "teach") return teach(request).dump();
    if (action == "teleop_input" || action == "teleop_end") return teleop_request(action, request).dump();
    if (action != "clear_protective_stop" && action != "robot_state")
      throw Error(AURA_NOT_SUPPORTED, "prog: maintain: unknown action '" + action +
                                          "' (this executor knows clear_protective_stop, robot_state, teach, teleop_input and teleop_end)");
    const bool running = (interpreter_ && !act::is_terminal(interpreter_->state())) || teleop_;
    json answer = prog::maintain_robot(action, ur_, robot_->state().available, guard_ ? &*guard_ : nullptr,
                                       events_.interrupted_run(), running ? "run " + std::to_string(current_run_) + " (" + current_skill_ + ")" : "",
                                       host());
    if (!ur_ || action == "robot_state") return answer.dump();
    host().info("prog: " + answer["message"].get<std::string>());
    events_.clear_interrupted();  // answered once: the robot is ready, the host may retry that run
    advance();  // the safety_cleared event reaches the world now
    return answer.dump();
  }

 private:
  // Teach-in (position_store.hpp): never while a program runs.
  json teach(const json& request) {
    if (interpreter_ && !act::is_terminal(interpreter_->state()))
      throw Error(AURA_BUSY, "prog: teach: run " + std::to_string(current_run_) + " (" + current_skill_ + ") is moving the arm");
    json answer = store_->teach(request, robot_->state(), config_.sim.limits);
    host().info("prog: teach: " + answer["message"].get<std::string>());
    emit();  // the new names reach the telemetry now
    return answer;
  }

  // Teleoperation (teleop_session.hpp): a run with no program; the arm follows the inputs.
  std::uint64_t start_teleop(const std::string& label) {
    interpreter_.reset();
    current_run_ = ++last_run_;
    current_skill_ = label;
    const auto on_stop = [this](const json& stop) {
      host().info("prog: teleoperation stopped the arm: " + stop["reason"].get<std::string>());
      emit_evidence(json{{"events", json::array({stop})}});
      emit();  // the telemetry says so now, not at the next evidence period
    };
    teleop_.emplace(current_run_, config_.teleop, config_.sim.limits, on_stop,
                    [this]() -> const act::CollisionChecker& { return checker_now(); });
    host().info("prog: run " + std::to_string(current_run_) + " is teleoperation ('" + label + "'): the arm follows teleop_input");
    // A live run steps the arm every control period of wall time while teleoperated, so a
    // lost input stream stops it within a period even without live_thread.
    if (live_clock_ && !config_.live_thread && !teleop_worker_.joinable())
      teleop_worker_ = std::thread([this] { teleop_loop(); });
    wake_.notify_all();
    emit();
    return current_run_;
  }

  json teleop_request(const std::string& action, const json& request) {
    const std::uint64_t run = request.value("run", std::uint64_t{0});
    if (!teleop_ || run != teleop_->run())
      throw Error(AURA_BUSY, "prog: " + action + ": run " + std::to_string(run) + " is not the teleoperation run" +
                                 (teleop_ ? " (that is run " + std::to_string(teleop_->run()) + ")" : " (none is running)"));
    if (action == "teleop_end") {
      end_teleop(AURA_RUN_SUCCEEDED, "teleoperation ended by the operator");
      return {{"action", action}, {"run", run}, {"ended", true}};
    }
    try {
      teleop_->input(request, *robot_, host().now_ns());
    } catch (const std::invalid_argument& e) {
      throw Error(AURA_INVALID_ARGUMENT, std::string("prog: ") + e.what());
    }
    return {{"action", action}, {"run", run}, {"moving", robot_->state().moving}};
  }

  void end_teleop(aura_run_state state, const std::string& message) {
    teleop_->stop(*robot_, message);
    aura::sdk::RunStatus st;
    st.state = state;
    st.progress = 1.0;
    st.message = message;
    const std::uint64_t run = teleop_->run();
    finished_[run] = st;
    teleop_.reset();
    host().info("prog: run " + std::to_string(run) + " (teleoperation) ended: " + message);
    host().run_finished(run, state, message);
    emit();
  }

  // Brings the twin and the program up to host time (offline mode; live mode's thread does it).
  void advance() {
    if (config_.live_thread) return;
    step_to(host().now_ns());
  }

  void step_to(std::int64_t now) {
    const bool running = interpreter_ && !reported_;
    if (teleop_) {
      if (guard_) guard_->observe_world(host().read_world());
      teleop_->advance(*robot_, now, guard_ ? &*guard_ : nullptr);
    } else if (guard_) {
      step_guarded(now);
    } else if (running) {
      interpreter_->advance_to(now);
      if (act::is_terminal(interpreter_->state())) finish();
    } else {
      robot_->sync(now);
    }
    events_.report(*robot_, running || teleop_ ? current_run_ : 0, current_skill_, now);
    maybe_emit();
  }

  // With separation monitoring: one control period at a time, the command applied after each.
  void step_guarded(std::int64_t now) {
    guard_->observe_world(host().read_world());
    if (const std::string problem = guard_->take_problem(); !problem.empty()) host().warn("prog: " + problem);
    const std::int64_t period = robot_->control_period_ns();
    guard_apply();
    while (robot_->state().time_ns + period <= now) {
      const std::int64_t next = robot_->state().time_ns + period;
      if (interpreter_ && !reported_) {
        interpreter_->advance_to(next);
        if (act::is_terminal(interpreter_->state())) finish();
      } else {
        robot_->sync(next);
      }
      guard_apply();
    }
  }

  // Evaluates the separation at the arm's state and makes the backend and the program follow.
  void guard_apply() {
    const act::RobotState& s = robot_->state();
    if (auto event = guard_->evaluate(static_cast<double>(s.time_ns) * 1e-9, s)) {
      if (interpreter_ && !reported_) event->update({{"run", current_run_}, {"skill", current_skill_}});
      host().info("prog: separation: " + event->dump());
      emit_evidence(json{{"events", json::array({*event})}, {"extensions", {{"separation", guard_->describe()}}}});
    }
    const act::SeparationCommand& c = guard_->command();
    const bool running = interpreter_ && !reported_;
    if (c.mode == act::SeparationMode::protective_stop) {
      if (running && guard_->latched() && !act::is_terminal(interpreter_->state())) {
        interpreter_->safety_interrupt("separation protective stop: " + guard_->describe().dump());
        finish();
      } else if (running && interpreter_->state() == act::RunState::running) {
        interpreter_->pause();
        paused_by_guard_ = true;
      }
      return;
    }
    if (paused_by_guard_ && running && interpreter_->state() == act::RunState::paused) interpreter_->resume();
    paused_by_guard_ = false;
    if (c.fraction != applied_fraction_) {
      robot_->set_speed_fraction(c.fraction);
      applied_fraction_ = c.fraction;
    }
  }

  void live_loop() {
    std::unique_lock lock(mutex_);
    const auto period = std::chrono::nanoseconds(robot_->control_period_ns());
    while (!quit_) {
      step_to(host().now_ns());
      wake_.wait_for(lock, period, [this] { return quit_; });
    }
  }

  void teleop_loop() {
    std::unique_lock lock(mutex_);
    const auto period = std::chrono::nanoseconds(robot_->control_period_ns());
    while (!quit_) {
      if (teleop_) step_to(host().now_ns());
      if (teleop_) wake_.wait_for(lock, period, [this] { return quit_; });
      else wake_.wait(lock, [this] { return quit_ || teleop_; });
    }
  }

  aura::sdk::RunStatus status_of(std::uint64_t run) {
    if (teleop_ && run == teleop_->run()) {
      aura::sdk::RunStatus st;
      st.state = AURA_RUN_RUNNING;
      st.message = "teleoperation: " + teleop_->describe().dump();
      return st;
    }
    if (run == current_run_ && interpreter_) {
      aura::sdk::RunStatus st;
      st.state = run_state(interpreter_->state());
      st.progress = interpreter_->progress();
      if (act::is_terminal(interpreter_->state())) {
        st.message = interpreter_->message();
      } else if (const act::Step* s = interpreter_->current_step()) {
        st.message = s->program + ":" + std::to_string(s->line) + ": " + s->text;
      }
      return st;
    }
    const auto it = finished_.find(run);
    if (it == finished_.end()) throw Error(AURA_NOT_FOUND, "prog: no run " + std::to_string(run));
    return it->second;
  }

  // Records the end of the current run once: history, run_finished, a last evidence.
  void finish() {
    if (reported_ || !interpreter_) return;
    reported_ = true;
    aura::sdk::RunStatus st = status_of(current_run_);
    finished_[current_run_] = st;
    host().info("prog: run " + std::to_string(current_run_) + " (" + current_skill_ + ") ended " +
                act::to_string(interpreter_->state()) + (st.message.empty() ? "" : ": " + st.message));
    host().run_finished(current_run_, st.state, st.message);
    emit();
  }

  void maybe_emit() {
    if (config_.evidence_rate_hz <= 0) return;
    const auto period = static_cast<std::int64_t>(1e9 / config_.evidence_rate_hz);
    const std::int64_t t = robot_->state().time_ns;
    if (last_evidence_ns_ && t < *last_evidence_ns_ + period) return;
    emit();
  }

  void emit() {
    if (config_.evidence_rate_hz <= 0) return;
    const act::RobotState& s = robot_->state();
    json robot = prog::robot_state_json(s);
    if (ur_) {
      const json modes = prog::ur_robot_state(*ur_, s.available);
      robot["safety_mode"] = modes["safety_mode"];
      robot["robot_mode"] = modes["robot_mode"];
    }
    if (store_->version() != positions_emitted_) robot["positions"] = store_->names();
    positions_emitted_ = store_->version();
    robot["mode"] = teleop_ ? "teleop" : "program";
    robot["teleop"] = teleop_ ? teleop_->describe() : json(nullptr);
    if (interpreter_) prog::add_program_state(robot, *interpreter_, current_run_, current_skill_);
    last_evidence_ns_ = s.time_ns;
    // Telemetry has no typed field in the scene schema: it goes to the untyped, key-wise
    // merged extensions (a null removes a key, as RFC 7386 says).
    emit_evidence(json{{"extensions", {{"robot", robot}}}});
  }

  // Evidence from status polls and the live thread alike: a refusal is logged, not thrown.
  void emit_evidence(const json& patch) const {
    if (const aura_status s = host().emit_evidence(patch.dump()); s != AURA_OK)
      host().warn(std::string("prog: the host refused the evidence with ") + aura::sdk::status_name(s));
  }

  // The task's collision checker with the held object as the gripper is now.
  const act::CollisionChecker& checker_now() {
    act::CollisionChecker& c = motions_->checker();
    const auto& held = motions_->options().held_when_closed;
    const bool closed = held && robot_->state().gripper > motions_->options().gripper_closed_threshold;
    if (closed != c.scene().held.has_value()) c.set_held(closed ? held : std::nullopt);
    return c;
  }

  // Joint moves at run time (motion_guard.hpp): checked against the scene with the held
  // object as the gripper is now, planned round it when allowed; a planned path is logged
  // and emitted as robot evidence ("planned_path") before the arm takes it.
  act::JointMoveGuard planning_guard() {
    auto guard = act::make_motion_guard([this]() -> const act::CollisionChecker& { return checker_now(); }, config_.planning);
    return [this, guard = std::move(guard)](const act::Step& step, const act::Joints& from, const act::Joints& to,
                                            std::optional<bool> plan) {
      act::JointMove m = guard(step, from, to, plan);
      if (!m.planned_path.empty()) {
        json event = prog::motion_planned_event(m, step, current_run_, current_skill_, motions_->checker().scene().tool.length, scene_);
        host().info("prog: run " + std::to_string(current_run_) + " " + step.file + ":" + std::to_string(step.line) +
                    ": planned " + std::to_string(m.planned_path.size()) + " waypoints round the collision: " + event.dump());
        emit_evidence(json{{"events", json::array({event})}, {"extensions", {{"robot", {{"planned_path", event}}}}}});
      }
      return m;
    };
  }

  void log_event(const act::ProgramEvent& e) {
    if (!event_log_) return;
    event_log_ << prog::event_line(e, current_run_, current_skill_).dump() << '\n';
    event_log_.flush();
  }

  Config config_;
  std::string task_dir_;
  json skills_ = json::array();
  act::NamedPositions positions_;
  std::unique_ptr<act::TaskMotionChecker> motions_;  // refers to positions_
  std::optional<prog::PositionStore> store_;         // positions_ and its file
  std::uint64_t positions_emitted_ = 0;              // the store's version the telemetry last listed
  std::unique_ptr<act::RobotBackend> robot_;
  act::UrBackend* ur_ = nullptr;  // robot_ when it is the real controller
  prog::RobotEventReporter events_;
  std::unique_ptr<act::Interpreter> interpreter_;
  std::optional<prog::SeparationGuard> guard_;
  std::optional<prog::TeleopSession> teleop_;  // while a teleoperation run has the arm
  bool paused_by_guard_ = false;
  double applied_fraction_ = 1.0;
  std::uint64_t current_run_ = 0, last_run_ = 0;
  std::string current_skill_;
  std::string scene_;           // what the current run is checked against
  std::string unsized_logged_;  // the last "no geometry" line logged (said once while it holds)
  bool reported_ = false;
  std::map<std::uint64_t, aura::sdk::RunStatus> finished_;
  std::optional<std::int64_t> last_evidence_ns_;
  std::ofstream event_log_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool quit_ = false;
  std::thread worker_;
  std::thread teleop_worker_;  // live runs without live_thread: steps while teleoperated
  bool live_clock_ = false;    // read_run's clock is "live"
};

}  // namespace

AURA_PLUGIN(ProgExecutor)
