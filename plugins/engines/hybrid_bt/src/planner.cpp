#include "auraplug/hybrid_bt/planner.hpp"

#include <algorithm>
#include <map>
#include <queue>
#include <string_view>
#include <unordered_map>
#include <utility>

namespace aura::hybrid_bt {

namespace {

constexpr std::size_t kPlain = static_cast<std::size_t>(-1);

// Resolves a general expression's fields over a planned state.
class StateResolver final : public task::FieldResolver {
 public:
  StateResolver(const std::map<std::string, std::size_t, std::less<>>& index, const std::vector<std::uint16_t>& state,
                const std::vector<task::Value>& table)
      : index_(index), state_(state), table_(table) {}
  std::optional<task::Value> lookup(std::string_view field) const override {
    const auto it = index_.find(field);
    if (it == index_.end() || state_[it->second] == 0) return std::nullopt;
    return table_[state_[it->second] - 1];
  }

 private:
  const std::map<std::string, std::size_t, std::less<>>& index_;
  const std::vector<std::uint16_t>& state_;
  const std::vector<task::Value>& table_;
};

std::string state_key(const std::vector<std::uint16_t>& state) {
  return {reinterpret_cast<const char*>(state.data()), state.size() * sizeof(std::uint16_t)};
}

}  // namespace

const task::Skill& GroundAction::skill(const CompiledTree& tree) const {
  const SkillLeaf& leaf = tree.skills[this->leaf];
  return instance == kPlain ? *leaf.skill : leaf.instances[instance];
}

std::string describe_call(const task::Skill& skill) {
  std::string out = skill.id;
  out += '(';
  bool first = true;
  for (const auto& [name, value] : skill.parameters) {
    if (!first) out += ", ";
    first = false;
    out.append(name).append("=").append(task::format_value(value));
  }
  out += ')';
  return out;
}

std::string describe_plan(const CompiledTree& tree, const PlanResult& plan) {
  std::string out;
  for (std::size_t i = 0; i < plan.moves.size(); ++i) {
    if (i) out += " → ";
    out += describe_call(plan.moves[i].skill(tree));
  }
  out.append(" (").append(std::to_string(plan.moves.size())).append(plan.moves.size() == 1 ? " move, " : " moves, ");
  out.append(std::to_string(plan.expanded)).append(" states expanded)");
  return out;
}

std::size_t Planner::field_index(const std::string& field) {
  const auto it = index_.find(field);
  if (it != index_.end()) return it->second;
  index_.emplace(field, fields_.size());
  fields_.push_back(field);
  return fields_.size() - 1;
}

Planner::ValueId Planner::value_id(const task::Value& value, std::vector<task::Value>& table) const {
  for (std::size_t i = 0; i < table.size(); ++i)
    if (task::values_equal(table[i], value)) return static_cast<ValueId>(i + 1);
  table.push_back(value);
  return static_cast<ValueId>(table.size());
}

Planner::Condition Planner::condition(const task::Expression& expression) {
  Condition out;
  if (auto terms = expression.as_assignments()) {
    for (const auto& [field, value] : *terms) out.terms.push_back({field_index(field), value_id(value, values_)});
  } else {
    out.general = &expression;
    for (const auto& field : expression.fields()) field_index(field);
  }
  return out;
}

Planner::Planner(const CompiledTree& tree) {
  max_depth_ = tree.config.planner_max_depth;
  max_expansions_ = static_cast<std::size_t>(tree.config.planner_max_expansions);
  const auto& goal = tree.task->profile.goal;
  if (goal) {
    has_goal_ = true;
    goal_ = condition(goal->achieved);
  }
  for (std::size_t leaf = 0; leaf < tree.skills.size(); ++leaf) {
    const SkillLeaf& skill_leaf = tree.skills[leaf];
    auto add = [&](std::size_t instance, const task::Skill& skill) {
      if (skill.effects.empty()) return;  // it changes nothing the planner sees
      Action action;
      action.pre = condition(skill.preconditions);
      for (const auto& effect : skill.effects)
        action.effects.push_back({field_index(effect.field), value_id(effect.value, values_)});
      actions_.push_back({leaf, instance});
      compiled_.push_back(std::move(action));
    };
    if (is_template(*skill_leaf.skill)) {
      for (std::size_t i = 0; i < skill_leaf.instances.size(); ++i) add(i, skill_leaf.instances[i]);
    } else {
      add(kPlain, *skill_leaf.skill);
    }
  }
  for (const Action& action : compiled_) {
    int writes = 0;
    for (const Term& effect : action.effects)
      for (const Term& term : goal_.terms)
        if (term.field == effect.field) {
          ++writes;
          break;
        }
    per_action_ = std::max(per_action_, writes);
  }
}

Planner::State Planner::initial(const SnapshotView& view, std::vector<task::Value>& table) const {
  State state(fields_.size(), 0);
  for (std::size_t i = 0; i < fields_.size(); ++i)
    if (auto value = view.lookup(fields_[i])) state[i] = value_id(*value, table);
  return state;
}

bool Planner::holds(const Condition& condition, const State& state, const std::vector<task::Value>& table) const {
  if (condition.general) return condition.general->holds(StateResolver(index_, state, table));
  for (const Term& term : condition.terms)
    if (state[term.field] != term.value) return false;
  return true;
}

int Planner::unmet(const State& state, const std::vector<bool>& skip, const std::vector<task::Value>& table) const {
  if (goal_.general) return holds(goal_, state, table) ? 0 : 1;
  int count = 0;
  for (std::size_t i = 0; i < goal_.terms.size(); ++i)
    if (!skip[i] && state[goal_.terms[i].field] != goal_.terms[i].value) ++count;
  return (count + per_action_ - 1) / per_action_;
}

// Goal terms whose object a human holds (its location is a human agent, or held_by names one).
std::vector<bool> Planner::held_terms(const CompiledTree& tree, const SnapshotView& view, PlanResult& out) const {
  std::vector<bool> skip(goal_.terms.size(), false);
  auto human = [&](std::string_view name) {
    return std::find(tree.human_agents.begin(), tree.human_agents.end(), name) != tree.human_agents.end();
  };
  for (std::size_t i = 0; i < goal_.terms.size(); ++i) {
    const std::string& field = fields_[goal_.terms[i].field];
    const std::string_view object = std::string_view(field).substr(0, field.find('.'));
    if (object.size() == field.size()) continue;
    if (human(view.object_string(object, "location")) || human(view.object_string(object, "held_by"))) {
      skip[i] = true;
      out.left_to_person.push_back(field);
    }
  }
  return skip;
}

PlanResult Planner::plan(const CompiledTree& tree, const SnapshotView& view, const FirstCheck& first_ok) const {
  PlanResult out;
  if (!has_goal_) return out;
  std::vector<task::Value> table = values_;
  State start = initial(view, table);
  const std::vector<bool> skip = held_terms(tree, view, out);
  PlanResult found = search(std::move(start), table, skip, &first_ok);
  found.left_to_person = std::move(out.left_to_person);
  return found;
}

PlanResult Planner::plan_after(const CompiledTree& tree, const SnapshotView& view, const task::Skill& move) const {
  PlanResult out;
  if (!has_goal_) return out;
  std::vector<task::Value> table = values_;
  State start = initial(view, table);
  for (const auto& effect : move.effects) {
    const auto it = index_.find(effect.field);
    if (it != index_.end()) start[it->second] = value_id(effect.value, table);
  }
  const std::vector<bool> skip = held_terms(tree, view, out);
  PlanResult found = search(std::move(start), table, skip, nullptr);
  found.left_to_person = std::move(out.left_to_person);
  return found;
}

// A*: nodes in `nodes`, the open list ordered by f, then h (nearer the goal first), then
// the order generated. A state is reopened only when reached with a smaller g.
PlanResult Planner::search(State start, const std::vector<task::Value>& table,
                           const std::vector<bool>& skip, const FirstCheck* first_ok) const {
  PlanResult out;
  struct Node {
    State state;
    std::int32_t parent;
    std::int32_t action;
    int g;
  };
  struct Open {
    int f, h;
    std::uint32_t seq;
    std::uint32_t node;
    bool operator>(const Open& o) const {
      if (f != o.f) return f > o.f;
      if (h != o.h) return h > o.h;
      return seq > o.seq;
    }
  };
  std::vector<Node> nodes;
  std::unordered_map<std::string, int> best_g;
  std::priority_queue<Open, std::vector<Open>, std::greater<>> open;
  out.heuristic = unmet(start, skip, table);
  if (out.heuristic == 0) {
    out.outcome = PlanResult::Outcome::holds;
    return out;
  }
  best_g.emplace(state_key(start), 0);
  nodes.push_back({std::move(start), -1, -1, 0});
  open.push({out.heuristic, out.heuristic, 0, 0});
  std::uint32_t seq = 1;
  while (!open.empty()) {
    const Open top = open.top();
    open.pop();
    const int g = nodes[top.node].g;
    if (g != best_g[state_key(nodes[top.node].state)]) continue;  // reached again more cheaply
    if (top.h == 0) {
      for (std::int32_t at = static_cast<std::int32_t>(top.node); nodes[at].parent >= 0; at = nodes[at].parent)
        out.moves.push_back(actions_[static_cast<std::size_t>(nodes[at].action)]);
      std::reverse(out.moves.begin(), out.moves.end());
      out.outcome = PlanResult::Outcome::found;
      return out;
    }
    if (out.expanded >= max_expansions_) {
      out.outcome = PlanResult::Outcome::limit;
      return out;
    }
    ++out.expanded;
    if (g >= max_depth_) continue;
    for (std::size_t a = 0; a < compiled_.size(); ++a) {
      const Action& action = compiled_[a];
      if (!holds(action.pre, nodes[top.node].state, table)) continue;
      if (first_ok && g == 0) {
        if (!(*first_ok)(actions_[a])) continue;
        ++out.first_moves;
      }
      State next = nodes[top.node].state;
      for (const Term& effect : action.effects) next[effect.field] = effect.value;
      const int h = unmet(next, skip, table);
      if (g + 1 + h > max_depth_) continue;
      auto [it, inserted] = best_g.emplace(state_key(next), g + 1);
      if (!inserted) {
        if (it->second <= g + 1) continue;
        it->second = g + 1;
      }
      nodes.push_back({std::move(next), static_cast<std::int32_t>(top.node), static_cast<std::int32_t>(a), g + 1});
      open.push({g + 1 + h, h, seq++, static_cast<std::uint32_t>(nodes.size() - 1)});
    }
  }
  out.outcome = PlanResult::Outcome::unreachable;
  return out;
}

}  // namespace aura::hybrid_bt
