// auraplug/hybrid_bt/planner.hpp -- a deterministic symbolic planner toward the profile's goal.
//
// The planner searches over the tree's ground skill instances (every binding of a template,
// SkillLeaf::instances, and every plain skill with effects) for the shortest sequence whose
// preconditions hold in turn and whose effects make the profile's goal hold, starting from
// the snapshot's values. A* with h = ceil(goal terms unmet / the most goal terms one action
// can write), which never overestimates, so the first plan found is a shortest one; ties go
// to the state nearer the goal, then to catalog (and instance) order, so the same snapshot
// always gives the same plan. The search stops at max_depth moves or max_expansions
// expanded states (PlannerConfig).
// A state holds the fields the goal and the preconditions read and the effects write; a
// field the snapshot does not know is unknown (a comparison on it fails). The first move
// must also pass the caller's check (the gates of the live snapshot: human priority, no
// repetition); later moves need only their preconditions in the planned state. A goal term
// on an object a human holds is left to the person (the search does not need it).
// plan_after() is the referee: it plans from the state one given move leaves.
// The Planner keeps indices into the tree it was built from, which must outlive it and be
// the one passed to plan(). THREAD: const after construction; plan() may run concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "auraplug/hybrid_bt/snapshot_view.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/task/expression.hpp"

namespace aura::hybrid_bt {

// A ground action: tree.skills[leaf], instance `instance` (npos: the plain skill itself).
struct GroundAction {
  std::size_t leaf = 0;
  std::size_t instance = static_cast<std::size_t>(-1);
  const task::Skill& skill(const CompiledTree& tree) const;
};

struct PlanResult {
  enum class Outcome : std::uint8_t {
    no_goal,      // the profile declares no goal
    holds,        // the goal holds already (no move needed)
    found,        // `moves` reaches the goal
    unreachable,  // proved: no sequence of at most max_depth moves reaches it
    limit,        // max_expansions states expanded before a plan was found (nothing proved)
  };
  Outcome outcome = Outcome::no_goal;
  std::vector<GroundAction> moves;          // found: the plan, first move first
  std::size_t expanded = 0;                 // states expanded
  std::size_t first_moves = 0;              // ground actions that could start the plan now
  std::vector<std::string> left_to_person;  // goal fields skipped: their object is in a human's hands
  int heuristic = 0;                        // h of the starting state
};

class Planner {
 public:
  explicit Planner(const CompiledTree& tree);

  // May the first move start now (the live gates)? Called in ground-action order.
  using FirstCheck = std::function<bool(const GroundAction&)>;

  PlanResult plan(const CompiledTree& tree, const SnapshotView& view, const FirstCheck& first_ok) const;
  // The plan that starts with `move` (its effects applied to the snapshot's values, its
  // preconditions not checked again): unreachable when no continuation reaches the goal.
  PlanResult plan_after(const CompiledTree& tree, const SnapshotView& view, const task::Skill& move) const;

  const std::vector<GroundAction>& actions() const { return actions_; }
  std::size_t field_count() const { return fields_.size(); }

 private:
  using ValueId = std::uint16_t;
  using State = std::vector<ValueId>;
  struct Term {
    std::size_t field;
    ValueId value;
  };
  // A condition: a conjunction of field == literal terms, or any other expression.
  struct Condition {
    std::vector<Term> terms;
    const task::Expression* general = nullptr;
  };
  struct Action {
    Condition pre;
    std::vector<Term> effects;
  };

  std::size_t field_index(const std::string& field);
  ValueId value_id(const task::Value& value, std::vector<task::Value>& table) const;
  Condition condition(const task::Expression& expression);
  State initial(const SnapshotView& view, std::vector<task::Value>& table) const;
  bool holds(const Condition& condition, const State& state, const std::vector<task::Value>& table) const;
  int unmet(const State& state, const std::vector<bool>& skip, const std::vector<task::Value>& table) const;
  PlanResult search(State start, const std::vector<task::Value>& table,
                    const std::vector<bool>& skip, const FirstCheck* first_ok) const;
  std::vector<bool> held_terms(const CompiledTree& tree, const SnapshotView& view, PlanResult& out) const;

  std::vector<std::string> fields_;
  std::map<std::string, std::size_t, std::less<>> index_;  // field -> index into fields_ and a State
  std::vector<task::Value> values_;  // ValueId - 1 -> value; 0 is unknown
  std::vector<GroundAction> actions_;
  std::vector<Action> compiled_;
  Condition goal_;
  bool has_goal_ = false;
  int per_action_ = 1;  // the most goal terms one action writes (h's divisor)
  int max_depth_ = 16;
  std::size_t max_expansions_ = 20000;
};

// "pick_and_place_item(destination=red_zone, item=red_cuboid_1) → ... (2 moves, 31 states expanded)"
std::string describe_plan(const CompiledTree& tree, const PlanResult& plan);
// "pick_and_place_item(destination=red_zone, item=red_cuboid_1)"
std::string describe_call(const task::Skill& skill);

}  // namespace aura::hybrid_bt
