// decision_pipeline.hpp (private to aura_runtime) -- from the engine's answer to the act.
//
// decide() asks the engine on the published snapshot, parses its answer once into a typed
// Decision (a malformed answer becomes WAIT, its problem logged and in the trace), adds
// the cause (the trigger and the first digest change of the cycle), records it (the world
// model's decision history, decisions.jsonl, the status, --print-decisions) and acts on it:
// EXECUTE_ACTION starts the skill unless the robot is busy (or the decision interrupts the
// running interruptible skill: it is cancelled first, interruption.cpp) or a safety rule holds, ABORT
// cancels the running skill, COMPLETE_TASK completes the task, SPEAK and ASK_HUMAN become
// robot_speech / robot_question events. enforce_safety() runs every safety rule after each
// commit and stops the robot for an ABORT rule; an operator's skill request takes the same
// path as EXECUTE_ACTION. THREAD: cycle thread only.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/decision/decision.hpp"
#include "aura/plugin/task_plugins.hpp"
#include "aura/runtime/run_options.hpp"
#include "aura/runtime/run_outputs.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/runtime/runtime_services.hpp"
#include "aura/runtime/safety_guard.hpp"
#include "aura/runtime/skill_dispatcher.hpp"
#include "aura/task/task.hpp"
#include "aura/world/world_model.hpp"
#include "manual_gates.hpp"
#include "run_report.hpp"
#include "skill_ledger.hpp"

namespace aura::runtime {

// Who a decision comes from, as a run records it (started_by): its "origin" ("operator",
// "safety_guard"), else the engine's "source" ("auto:<id>", "reactive:<rule>", ...), else "".
std::string decision_origin(const decision::Decision& d);

class DecisionPipeline {
 public:
  DecisionPipeline(const task::Task& task, const RunOptions& options, plugin::DecisionEngineInstance* engine,
                   RuntimeServices& services, world::WorldModel& world, RunOutputs& outputs,
                   SkillDispatcher& dispatcher, SkillLedger& ledger, SafetyGuard& guard, SafetyLog& safety)
      : task_(task),
        options_(options),
        engine_(engine),
        services_(services),
        world_(world),
        outputs_(outputs),
        dispatcher_(dispatcher),
        ledger_(ledger),
        guard_(guard),
        safety_(safety),
        manual_(task) {}

  // Asks the engine (none: nothing happens), records and acts on its decision.
  void decide(double t, const char* trigger);
  // Every safety rule after a commit; true when an ABORT rule stopped the robot (the
  // engine is not asked in this cycle).
  bool enforce_safety(double t);
  // An operator's skill request (RuntimeControl): the safety rules, the robot idle, then the
  // engine's gates (manual_gates.hpp) unless forced with a reason; then started like an
  // engine's EXECUTE_ACTION and recorded with origin "operator" (and forced / force_reason).
  CommandResult execute(const ExecuteSkill& c, double t);
  // "<rule id>: <message>" of the first safety rule that holds now.
  std::optional<std::string> safety_violation() const;
  // Why no motion may start now although no safety rule holds: a safety-critical monitor
  // is degraded (set every cycle by the runtime). While it is set, EXECUTE_ACTION and
  // operator triggers are refused; nullopt releases the robot.
  void set_monitor_hold(std::optional<std::string> why) { monitor_hold_ = std::move(why); }
  const std::optional<std::string>& monitor_hold() const { return monitor_hold_; }

  // Called after every decision is acted on (the runtime's voice and dialogue: SPEAK and
  // ASK_HUMAN spoken, an answer closing the question's context).
  void set_after_act(std::function<void(const decision::Decision&, double)> hook) { after_act_ = std::move(hook); }

  double last_decide_t() const { return last_decide_t_; }
  std::uint64_t ticks() const { return ticks_; }
  nlohmann::json by_type() const;  // {type: count} for the types that occurred
  nlohmann::json recent() const { return nlohmann::json(recent_); }

 private:
  nlohmann::json decision_cause(const char* trigger) const;
  void record(const decision::Decision& d, const nlohmann::json& row);
  void print(const decision::Decision& d, double t);
  void act(const decision::Decision& d, double t);
  void start_skill(const decision::Decision& d, double t);
  // interruption.cpp: `d` names the running run in "interrupts" and its skill is
  // interruptible (else `d` is ignored: the run finishes first); interrupt() cancels it
  // through the executor and records it (SkillLedger::interrupted).
  bool may_interrupt(const decision::Decision& d) const;
  void interrupt(const decision::Decision& d, double t);

  const task::Task& task_;
  const RunOptions& options_;
  plugin::DecisionEngineInstance* engine_;
  RuntimeServices& services_;
  world::WorldModel& world_;
  RunOutputs& outputs_;
  SkillDispatcher& dispatcher_;
  SkillLedger& ledger_;
  SafetyGuard& guard_;
  SafetyLog& safety_;
  ManualGates manual_;
  std::uint64_t ticks_ = 0;
  std::array<std::uint64_t, decision::kDecisionTypes.size()> by_type_{};
  std::deque<nlohmann::json> recent_;  // the last 200 rows, for the published status
  double last_decide_t_ = -1e300;
  std::string last_printed_;
  std::function<void(const decision::Decision&, double)> after_act_;
  std::optional<std::string> monitor_hold_;
  std::string last_hold_refusal_;
};

}  // namespace aura::runtime
