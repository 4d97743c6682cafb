// manual_gates.hpp (private to aura_runtime) -- the engine's gates for an operator's request.
//
// An operator's skill request (REST POST /api/skills/<id>/execute) is checked against the
// same gates the hybrid_bt engine checks before it dispatches (aura/task/skill_gates.hpp),
// on the same published snapshot: no repetition, the DAG trigger steps, the robot idle, the
// preconditions and human priority (the request is no gesture or utterance, so it counts).
// The policy is the task's decision_engine config as hybrid_bt reads it: max_attempts
// (default 1) and active_work {condition, held_objects} (docs/decision-engine.md). A
// template is bound to the request's parameters first (task::instantiate_skill); a binding
// that fails is refused with code "rejected" and is never forced. THREAD: cycle thread only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/runtime/runtime_control.hpp"
#include "aura/task/skill_gates.hpp"
#include "aura/task/task.hpp"

namespace aura::runtime {

struct ManualVerdict {
  // Set when the request may not start: code "rejected" (the parameters do not bind) or
  // "refused" (a gate failed), and the reason.
  std::optional<CommandResult> refusal;
  std::string passed;  // the gates that passed, for the decision's trace
  bool can_force() const { return refusal && refusal->code == "refused"; }
};

class ManualGates {
 public:
  explicit ManualGates(const task::Task& task);

  // `skill` with the request's `parameters`, on the published snapshot's JSON.
  ManualVerdict check(const task::Skill& skill, const nlohmann::json& parameters, const nlohmann::json& snapshot) const;

 private:
  task::GatePolicy policy() const;

  const task::Task& task_;
  std::int64_t max_attempts_ = 1;
  bool held_objects_ = true;
  std::optional<task::Expression> active_work_;
  std::vector<std::string> humans_;
};

}  // namespace aura::runtime
