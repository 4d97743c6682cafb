// The tick's planner path (tick.hpp, planner.hpp): the goal's moves without a model, and
// the referee of the model's moves.
#include <string>

#include "tick.hpp"

namespace aura::hybrid_bt {

namespace {

constexpr std::string_view kLabel = "fallback:planner";

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

}  // namespace

bool Tick::planner_on() const {
  return tree_.config.planner_use != PlannerUse::off && tree_.config.mode != Mode::llm_only && tree_.task->profile.goal;
}

// The first move passes the live gates (human priority, no repetition, robot idle,
// preconditions), as a model's or the dispatch branch's skill would.
bool Tick::first_move_ok(const GroundAction& action) {
  const SkillLeaf& leaf = tree_.skills[action.leaf];
  if (action.instance == static_cast<std::size_t>(-1)) return gates_.skill(leaf, /*check_robot=*/true, /*asked=*/false).passed();
  SkillLeaf bound;
  bound.skill = &action.skill(tree_);
  bound.label = leaf.label;
  bound.touched_objects = touched_objects(*tree_.task, *bound.skill);
  return gates_.skill(bound, /*check_robot=*/true, /*asked=*/false).passed();
}

void Tick::plan_goal(std::string_view note) {
  const PlanResult plan = planner_.plan(tree_, view_, [this](const GroundAction& a) { return first_move_ok(a); });
  const task::Evaluation goal = tree_.task->profile.goal->achieved.evaluate(view_);
  writer_.plan(kLabel, plan, note, goal);
  using Outcome = PlanResult::Outcome;
  std::string message;
  switch (plan.outcome) {
    case Outcome::found: {
      const task::Skill& skill = plan.moves.front().skill(tree_);
      const nlohmann::json target = skill.parameters.empty() ? nlohmann::json() : bound_arguments(skill);
      return decide(DecisionType::execute_action, std::string(kLabel), "", 1.0, &skill, &target);
    }
    case Outcome::holds:
      message = "the rest of the goal is in the person's hands: " + joined(plan.left_to_person);
      break;
    case Outcome::unreachable:
      message = "goal unreachable: no plan of at most " + std::to_string(tree_.config.planner_max_depth) + " moves from here (" +
                std::to_string(plan.expanded) + " states expanded)";
      break;
    case Outcome::limit:
      message = "goal not planned: no plan found within " + std::to_string(tree_.config.planner_max_expansions) +
                " expanded states";
      break;
    case Outcome::no_goal: message = "no goal"; break;
  }
  decide(DecisionType::wait, std::string(kLabel), std::move(message), 1.0);
}

std::string Tick::referee(const task::Skill& move) const {
  if (!tree_.config.planner_referee || !planner_on()) return {};
  const task::Evaluation goal = tree_.task->profile.goal->achieved.evaluate(view_);
  if (goal.holds) return {};
  const PlanResult plan = planner_.plan_after(tree_, view_, move);
  if (plan.outcome != PlanResult::Outcome::unreachable) return {};
  std::string out = "the planner proves the goal cannot be reached after it (no plan of at most ";
  out.append(std::to_string(tree_.config.planner_max_depth)).append(" more moves, ");
  out.append(std::to_string(plan.expanded)).append(" states expanded; goal: ");
  append_facts(out, goal.facts);
  out += ')';
  return out;
}

void Tick::no_answer(std::string_view label, const ModelSituation& situation, const std::string& reason) {
  if (situation.reason != ModelReason::goal || !planner_on()) return refuse(label, situation, reason);
  memory_.goal_model_failed = true;
  plan_goal("model: " + reason);
}

}  // namespace aura::hybrid_bt
