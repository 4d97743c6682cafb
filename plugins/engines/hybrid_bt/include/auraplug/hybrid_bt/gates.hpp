// auraplug/hybrid_bt/gates.hpp -- the checks the tree's leaves make, as values.
//
// A check reads a few facts of the snapshot and says whether it passed; it returns them as
// a value (which field, its value, pass or fail, why) and renders nothing. The engine acts
// on these values, and trace_writer.hpp alone turns them into the ✓/✗ trace lines, as
// BehaviorTree.CPP keeps its loggers apart from its nodes. The gates every skill passes
// (docs/decision-engine.md, "The gates") are GateResult; the reactive triggers, the
// low-confidence and goal checks of the fallback and the idle leaf have their own values.
// A value borrows: it points into the tree, the skill checked and the snapshot, which must
// outlive it. THREAD: a Gates object serves one tick on one thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "auraplug/hybrid_bt/interruption.hpp"
#include "auraplug/hybrid_bt/snapshot_view.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/task/expression.hpp"
#include "aura/task/skill_gates.hpp"

namespace aura::hybrid_bt {

// The skill gates are the core's (aura/task/skill_gates.hpp), which the runtime's manual
// triggers check too; a GateResult adds the leaf it was checked for.
using task::Gate;
using task::HumanActivity;

struct GateResult : task::SkillGates {
  const SkillLeaf* leaf = nullptr;
  // The affordance gate was checked (tree.affordance_gate and the core gates passed);
  // affordance_verdict: the monitor had a verdict on the skill (none yet: it passes).
  bool affordance_checked = false;
  bool affordance_verdict = false;
};

// The affordance monitor's reasons for `skill` (a bound template: its template's) from
// extensions.affordance.infeasible in the snapshot; nullptr when it marks it feasible or
// has no verdict. *known: it has a verdict (listed feasible or infeasible).
const nlohmann::json* affordance_reasons(const SnapshotView& view, const task::Skill& skill, bool* known = nullptr);

// A timer rule: due, or when it will be (every_s: next_at; after_s: due_at, fired_once).
struct TimerCheck {
  enum class State : std::uint8_t { due, next_at, fired_once, due_at };
  State state = State::due;
  double t = 0.0;   // the snapshot's clock
  double at = 0.0;  // next_at / due_at: when it is due; fired_once: when it fired
};

// One reactive leaf: its trigger, then its condition, then (EXECUTE_ACTION) its skill's gates.
struct ReactiveCheck {
  const ReactiveLeaf* leaf = nullptr;
  bool fired = false;
  TimerCheck timer;                  // timer rules
  std::optional<std::size_t> event;  // other rules: the first cycle event that matched
  std::string_view utterance;        // utterance rules: that event's text
  bool condition_checked = false;    // the rule has a condition and the trigger fired
  task::Evaluation condition;
  bool gates_checked = false;        // EXECUTE_ACTION and the condition held
  GateResult gates;
  Interruption interruption;         // EXECUTE_ACTION: the running skill, and whether it may be interrupted
  // The matched event is the rule's once trigger and condition hold, even when the skill's
  // gates then fail: the fallback does not see it as unhandled.
  bool consumed() const { return event && (!condition_checked || condition.holds); }
};

// The action_mapping leaf: the first unhandled utterance naming a mapped phrase.
struct PhraseCheck {
  std::optional<std::size_t> event;  // that utterance's index among the cycle events
  std::string_view utterance;
  const MappedPhrase* phrase = nullptr;
  GateResult gates;                  // its skill's gates (checked when a phrase matched)
  Interruption interruption;
  bool fired() const { return phrase && gates.passed(); }
};

// The fallback's low-intent-confidence check (off: no field, or turned off in the config).
struct ConfidenceCheck {
  enum class State : std::uint8_t { off, not_reported, unknown, not_numeric, high, low };
  State state = State::off;
  double confidence = 0.0;
  double threshold = 0.0;
};

// The goal-driven fallback (hybrid): why the model is asked now, or why not.
struct GoalCheck {
  enum class State : std::uint8_t { no_goal, holds, waits_for_step, robot_busy, run_just_ended, asked_recently, no_candidate, pending };
  State state = State::no_goal;
  std::string_view step;         // waits_for_step: the goal_after_steps step
  std::string_view step_status;  // its status; "" = unknown
  std::string_view robot;        // robot_busy: robot.status; "" = unknown
  double ended = 0.0;            // run_just_ended: when the run ended
  double asked = 0.0;            // asked_recently: the last goal-driven call
  double next = 0.0;             // asked_recently: the next one
  task::Evaluation achieved;     // the goal's facts
  std::vector<std::size_t> candidates;  // pending: the skills serving the goal that pass the gates
  bool ask() const { return state == State::pending; }
};

// The idle leaf: a terminal step completed (or complete == true), and a skill still running.
struct IdleCheck {
  std::string_view done_step;         // the first completed terminal step
  bool complete_flag = false;         // no such step, but the snapshot's complete is true
  const task::Skill* running = nullptr;  // the first catalog skill still running
  bool done() const { return !done_step.empty() || complete_flag; }
};

class Gates {
 public:
  Gates(const CompiledTree& tree, const SnapshotView& view) : tree_(tree), view_(view) {}

  // Every gate of `leaf` in order, stopping at the first that fails; last, when the tree's
  // affordance gate is on, the affordance monitor's verdict (Gate::affordance). A template (or its
  // instance) runs once per argument set: for it, no repetition is "not running" and fewer
  // than max_attempts failed runs with those arguments. check_robot: the dispatch branch
  // checks the robot once for all its leaves. asked: a gesture or utterance asked, so human
  // priority is not checked.
  GateResult skill(const SkillLeaf& leaf, bool check_robot, bool asked);
  // Every catalog skill that passes the gates now (robot included), as indices.
  std::vector<std::size_t> feasible(bool asked);
  ReactiveCheck reactive(const ReactiveLeaf& leaf, const std::map<std::string, double>& timers);
  // handled: the cycle events a rule consumed (never matched again).
  PhraseCheck phrase(const std::vector<bool>& handled);
  ConfidenceCheck confidence() const;
  // goal_asked_t: the time of the last goal-driven model call, if any.
  GoalCheck goal(std::optional<double> goal_asked_t);
  IdleCheck idle() const;

 private:
  task::GatePolicy policy() const;
  TimerCheck timer(const task::ReactiveRule& rule, const std::map<std::string, double>& timers) const;
  std::optional<std::size_t> matching_event(const ReactiveLeaf& leaf) const;

  const CompiledTree& tree_;
  const SnapshotView& view_;
  std::optional<task::Evaluation> active_work_;  // evaluated once per tick, when first needed
};

// A string member of a cycle event ("" when absent or not a string).
std::string_view event_string(const nlohmann::json& event, std::string_view key);

}  // namespace aura::hybrid_bt
