#include "tick.hpp"

#include <algorithm>
#include <utility>

namespace aura::hybrid_bt {

void Tick::run() {
  if (!safety()) {
    if (tree_.config.mode == Mode::llm_only) {
      path_.decided = Branch::model;
      llm_only();
    } else if (!reactive()) {
      const std::vector<std::size_t> eligible = dispatch();
      if (eligible.size() != 1 && !fallback(eligible)) idle();
    }
  }
  out_.nodes_visited = tree_.nodes_visited(path_);
}

bool Tick::safety() {
  if (tree_.safety.empty()) writer_.no_rules("safety");
  for (std::size_t i = 0; i < tree_.safety.size(); ++i) {
    const SafetyLeaf& leaf = tree_.safety[i];
    const task::Evaluation evaluation = leaf.rule->condition.evaluate(view_);
    writer_.safety(leaf, evaluation);
    if (!evaluation.holds) continue;
    path_ = {Branch::safety, i, true};
    decide(leaf.decision, leaf.label, leaf.rule->message, 1.0);
    return true;
  }
  return false;
}

bool Tick::reactive() {
  if (tree_.reactive.empty()) writer_.no_rules("reactive");
  for (std::size_t i = 0; i < tree_.reactive.size(); ++i) {
    const ReactiveLeaf& leaf = tree_.reactive[i];
    const ReactiveCheck check = gates_.reactive(leaf, memory_.timers);
    writer_.reactive(check);
    if (check.consumed()) handled_[*check.event] = true;
    if (!check.fired) continue;
    path_ = {Branch::reactive, i, true};
    const auto& rule = *leaf.rule;
    if (leaf.decision == DecisionType::execute_action)
      decide(leaf.decision, leaf.label, rule.message, 1.0, tree_.skills[leaf.skill].skill, &leaf.target);
    else
      decide(leaf.decision, leaf.label, rule.message, 1.0);
    if (rule.on == task::ReactiveRule::Trigger::timer) memory_.timers[rule.id] = view_.t();
    if (check.interruption.allowed) out_.interrupts = check.interruption.running->id;
    return true;
  }
  return mapped_phrase();
}

// The reactive branch's last leaf: an utterance naming an action_mapping phrase.
bool Tick::mapped_phrase() {
  if (tree_.phrases.empty()) return false;
  const PhraseCheck check = gates_.phrase(handled_);
  writer_.phrase(check);
  if (check.event) handled_[*check.event] = true;  // named a phrase: not the fallback's
  if (!check.fired()) return false;
  path_ = {Branch::reactive, tree_.reactive.size(), true};
  const SkillLeaf& leaf = tree_.skills[check.phrase->skill];
  decide(DecisionType::execute_action, std::string(kActionMappingLabel), "", 1.0, leaf.skill, &leaf.target);
  if (check.interruption.allowed) out_.interrupts = check.interruption.running->id;
  return true;
}

std::vector<std::size_t> Tick::dispatch() {
  std::vector<std::size_t> eligible;
  if (tree_.dispatch.empty()) {
    writer_.dispatch_empty();
    return eligible;
  }
  const std::string_view robot = view_.robot_status();
  if (robot != "idle") {
    path_.dispatch_leaves = false;
    writer_.dispatch_robot(robot);
    return eligible;
  }
  for (std::size_t index : tree_.dispatch) {
    const SkillLeaf& leaf = tree_.skills[index];
    const GateResult gates = gates_.skill(leaf, /*check_robot=*/false, /*asked=*/false);
    writer_.skill(leaf, gates);
    if (gates.passed()) eligible.push_back(index);
  }
  if (eligible.size() == 1) {
    const SkillLeaf& leaf = tree_.skills[eligible.front()];
    path_.decided = Branch::dispatch;
    decide(DecisionType::execute_action, leaf.label, "", 1.0, leaf.skill, &leaf.target);
  } else if (eligible.size() > 1) {
    writer_.conflict(eligible);
  }
  return eligible;
}

bool Tick::fallback(const std::vector<std::size_t>& eligible) {
  const bool bt_only = tree_.config.mode == Mode::bt_only;
  const std::string_view label = bt_only ? "fallback:ask_human" : "fallback:llm";
  const bool goal_checked = !bt_only || (planner_on() && tree_.task->profile.goal);
  ConfidenceCheck confidence;
  GoalCheck goal;
  std::optional<ModelSituation> found = situation(eligible, confidence, goal_checked ? &goal : nullptr);
  if (!found && planner_on() && goal.state == GoalCheck::State::asked_recently && memory_.goal_model_failed) {
    path_.decided = Branch::fallback;
    std::string note = "the model call at ";
    append_number(note, goal.asked);
    note += " s failed, next at ";
    append_number(note, goal.next);
    plan_goal(note.append(" s"));
    return true;
  }
  if (!found) {
    writer_.no_fallback(label, confidence, goal_checked ? &goal : nullptr);
    return false;
  }
  path_.decided = Branch::fallback;
  if (found->reason == ModelReason::goal && planner_on() && (bt_only || tree_.config.planner_use == PlannerUse::first)) {
    plan_goal("");
    return true;
  }
  if (found->reason == ModelReason::conflict && dialogue_answer(*found)) return true;
  if (bt_only) {
    writer_.ask_human(label, *found);
    decide(DecisionType::ask_human, std::string(label), clarifying_question(*found), 1.0);
    return true;
  }
  if (found->reason != ModelReason::conflict && found->reason != ModelReason::goal)
    found->candidates = gates_.feasible(found->asked_by_human);
  if (found->reason == ModelReason::goal) memory_.goal_asked_t = view_.t();
  const bool answered = found->reason == ModelReason::conflict && free_answer(*found);
  ask_model(*found, answered ? "dialogue:model" : label);  // "dialogue...": the runtime closes the question
  return true;
}

void Tick::idle() {
  const IdleCheck check = gates_.idle();
  writer_.idle(check);
  if (check.done() && !check.running) decide(DecisionType::complete_task, "idle:complete", "", 1.0);
  else decide(DecisionType::wait, "idle:wait", "", 1.0);
}

void Tick::decide(DecisionType type, std::string source, std::string message, double confidence, const task::Skill* skill,
                  const nlohmann::json* target) {
  out_.type = type;
  out_.source = std::move(source);
  out_.message = std::move(message);
  out_.confidence = std::clamp(confidence, 0.0, 1.0);
  out_.action = skill ? skill->id : std::string();
  out_.target = target ? *target : nlohmann::json();
}

}  // namespace aura::hybrid_bt
