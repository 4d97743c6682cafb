// auraplug/hybrid_bt/trace_writer.hpp -- the decision trace, rendered from the checks' values.
//
// The engine ticks the tree and hands each visited leaf's value (gates.hpp) to a
// TraceWriter, which appends that leaf's one line to the decision's trace: its label, ✓
// when it passed or ✗ when it did not, and the facts it read as `field == value`
// ("unknown" when missing), e.g.
//   auto:move_resin_to_workplace ✓ trigger place_cup_on_scale done; resin_added == false
// This is the only place that knows the trace's wording (docs/decision-engine.md,
// "Decisions"). The free functions format the same facts for decision text that is not
// trace: a model situation's detail and a refused answer's reason.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "auraplug/hybrid_bt/gates.hpp"
#include "auraplug/hybrid_bt/model_prompt.hpp"
#include "auraplug/hybrid_bt/planner.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/task/expression.hpp"

namespace aura::hybrid_bt {

// "%.2f" of `value`, appended.
void append_number(std::string& out, double value);
// "field == value; field unknown; ...".
using task::append_facts;  // aura/task/skill_gates.hpp
// "a, b": the ids of tree.skills[indices].
void append_skill_ids(std::string& out, const CompiledTree& tree, const std::vector<std::size_t>& indices);
// " ✓ facts" when every gate passed, else " ✗ " and why the first failed gate failed.
void append_gates(std::string& out, const CompiledTree& tree, const GateResult& gates);

class TraceWriter {
 public:
  TraceWriter(const CompiledTree& tree, std::vector<std::string>& trace) : tree_(tree), trace_(trace) {}

  void no_rules(std::string_view branch);  // "safety: no rules"
  void safety(const SafetyLeaf& leaf, const task::Evaluation& evaluation);
  void reactive(const ReactiveCheck& check);
  void phrase(const PhraseCheck& check);
  void dispatch_empty();
  void dispatch_robot(std::string_view robot);
  void skill(const SkillLeaf& leaf, const GateResult& gates);
  void conflict(const std::vector<std::size_t>& eligible);
  // The fallback found no situation; goal is null when it was not checked (bt-only).
  void no_fallback(std::string_view label, const ConfidenceCheck& confidence, const GoalCheck* goal);
  void ask_human(std::string_view label, const ModelSituation& situation);
  // The open question's answer (docs/voice.md "Dialogue"): `heard` chose `skill`.
  void dialogue_answer(std::string_view question, std::string_view heard, std::string_view skill);
  void model_refused(std::string_view label, const ModelSituation& situation, std::string_view reason);
  // `call`: the skill with its arguments; gates: the checks the answer passed.
  void model_executed(std::string_view label, const ModelSituation& situation, const ModelAnswer& answer,
                      std::string_view call, const GateResult& gates);
  void model_answered(std::string_view label, const ModelSituation& situation, const ModelAnswer& answer);
  void idle(const IdleCheck& check);
  // The planner's line (trace_plan.cpp): the plan and why its first move, or why there is
  // none; `note`: why the planner and not the model decides ("" when nothing to say).
  void plan(std::string_view label, const PlanResult& plan, std::string_view note, const task::Evaluation& goal);

 private:
  std::string& line(std::string_view label);  // a new trace line starting with `label`
  void append_model_head(std::string& out, const ModelSituation& situation) const;

  const CompiledTree& tree_;
  std::vector<std::string>& trace_;
};

}  // namespace aura::hybrid_bt
