// aura/task/skill_gates.hpp -- the gates a skill passes before it may start, as values.
//
// The one definition of docs/decision-engine.md, "The gates", in order: no repetition (not
// running; a plain skill not succeeded and fewer than max_attempts attempts; a bound
// template fewer than max_attempts failed runs with its arguments), the DAG trigger steps
// completed, the robot idle, some argument set meeting the preconditions (a template with
// instances), the preconditions, and human priority (a human holds an object the skill
// touches, or the active_work condition holds). The hybrid_bt engine's leaves and the
// runtime's manual triggers (REST POST /api/skills/<id>/execute) both call
// check_skill_gates() on the same published snapshot, so an operator is refused exactly
// what the engine would not dispatch. The result borrows from the skill, the snapshot and
// the policy, which must outlive it; append_gate_failure() renders why it failed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aura/task/expression.hpp"
#include "aura/task/snapshot_view.hpp"
#include "aura/task/task.hpp"

namespace aura::task {

// Human priority: why the human counts as actively working with a skill.
struct HumanActivity {
  bool active = false;
  std::string_view object;     // a touched object a human holds ("" when active_work decided)
  std::string_view attribute;  // "location" or "held_by"
  std::string_view holder;     // the human agent it names
  const Evaluation* active_work = nullptr;  // the policy's condition, when it holds
};

// The gates in the order they are checked; none = every gate passed.
enum class Gate : std::uint8_t {
  none,
  running,            // no repetition: the skill is running
  already_ran,        // no repetition: succeeded, or max_attempts runs used (not templates)
  argument_failures,  // a bound template failed max_attempts runs with these arguments
  trigger,            // DAG dependencies: a trigger_after_steps step is not completed
  robot,              // the robot is not idle
  instances,          // a template: no argument set meets the preconditions
  preconditions,      // the skill's preconditions do not hold
  human,              // human priority: the human is actively working
  // The affordance monitor marks the skill infeasible (extensions.affordance). Never set by
  // check_skill_gates(): a caller that honours the monitor's verdict (the hybrid_bt
  // engine's "affordance.gate") sets it, with the monitor's reasons, after the others pass.
  affordance,
};

struct SkillGates {
  Gate failed = Gate::none;          // the first gate that failed
  bool robot_checked = false;        // the robot-idle gate was part of the check
  SkillRun run;                      // the skill's runs (no repetition)
  std::int64_t argument_failures = 0;
  std::string_view step;             // trigger: the first step not completed
  std::string_view step_status;      // its status; "" = unknown
  std::string_view robot;            // robot.status; "" = unknown
  std::size_t instances_total = 0;      // argument sets of a template checked
  std::size_t instances_meeting = 0;    // argument sets whose preconditions hold
  std::size_t instances_exhausted = 0;  // argument sets that failed max_attempts runs
  Evaluation preconditions;          // read when the skill has preconditions
  HumanActivity human;
  std::vector<std::string_view> affordance;  // affordance: the monitor's reasons (borrowed from the snapshot)
  bool passed() const { return failed == Gate::none; }
};

// What the gates are configured with (the hybrid_bt engine's config; docs/decision-engine.md).
struct GatePolicy {
  std::int64_t max_attempts = 1;
  bool held_objects_block = true;                         // active_work.held_objects
  const Expression* active_work = nullptr;                // active_work.condition, bound; null: none
  const std::vector<std::string>* human_agents = nullptr;  // the scene's human agents; null: none
};

// A template: it declares parameter_kinds and is no instance.
bool is_template(const Skill& skill);
// The scene objects a skill touches: those its parameters name and those its effects write.
std::vector<std::string> touched_objects(const Task& task, const Skill& skill);
// robot_skills.json's `interruptible` (an instance inherits its template's; default true):
// a higher-priority decision may cancel a run of the skill (docs/decision-engine.md,
// "Interrupting a running skill"); false: a run finishes first unless safety stops it.
bool interruptible(const Task& task, const Skill& skill);
// The scene's human agents, in scene order.
std::vector<std::string> human_agents(const Task& task);

// Every gate of `skill` in order, stopping at the first that fails. `instances`: a
// template's argument sets (empty for anything else). check_robot: include the robot-idle
// gate. asked: a human asked (gesture, utterance), so human priority is not checked.
// active_work_cache: the active_work condition evaluated once per snapshot (reset it when
// the snapshot changes).
SkillGates check_skill_gates(const Skill& skill, const std::vector<Skill>& instances,
                             const std::vector<std::string>& touched, const GatePolicy& policy,
                             const SnapshotView& view, bool check_robot, bool asked,
                             std::optional<Evaluation>& active_work_cache);

// "field == value; field unknown" of an evaluation's facts.
void append_facts(std::string& out, const std::vector<Fact>& facts);
// Why a failed check failed ("trigger add_resin pending", "preconditions: roller.location ==
// workplace", ...); nothing when it passed.
void append_gate_failure(std::string& out, const SkillGates& gates, const GatePolicy& policy);

}  // namespace aura::task
