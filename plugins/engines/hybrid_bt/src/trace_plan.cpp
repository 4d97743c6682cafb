// The planner's trace line (trace_writer.hpp, TraceWriter::plan).
#include "auraplug/hybrid_bt/trace_writer.hpp"

namespace aura::hybrid_bt {

namespace {

constexpr std::string_view kPass = " \xE2\x9C\x93 ";  // " ✓ "
constexpr std::string_view kFail = " \xE2\x9C\x97 ";  // " ✗ "

}  // namespace

// fallback:planner ✓ goal not achieved: <facts>; plan: a → b (2 moves, 31 states expanded);
//   first move a: the first step of a shortest plan (A*, h = 2 goal terms unmet), passes the
//   gates now (5 of 25 moves could start) → EXECUTE_ACTION
void TraceWriter::plan(std::string_view label, const PlanResult& plan, std::string_view note, const task::Evaluation& goal) {
  using Outcome = PlanResult::Outcome;
  std::string& out = line(label);
  out += plan.outcome == Outcome::found ? kPass : kFail;
  if (!note.empty()) out.append("(").append(note).append(") ");
  out += "goal not achieved: ";
  append_facts(out, goal.facts);
  if (!plan.left_to_person.empty()) {
    out += "; left to the person (held): ";
    for (std::size_t i = 0; i < plan.left_to_person.size(); ++i) out.append(i ? ", " : "").append(plan.left_to_person[i]);
  }
  switch (plan.outcome) {
    case Outcome::found: {
      out.append("; plan: ").append(describe_plan(tree_, plan));
      out.append("; first move ").append(describe_call(plan.moves.front().skill(tree_)));
      out.append(": the first step of a shortest plan (A*, h = ").append(std::to_string(plan.heuristic));
      out.append(" goal terms unmet), passes the gates now (").append(std::to_string(plan.first_moves));
      out.append(" moves could start; ties go to catalog order) → EXECUTE_ACTION");
      return;
    }
    case Outcome::holds: out += "; nothing left for the robot → WAIT"; return;
    case Outcome::unreachable:
      out.append("; plan: none, the goal is unreachable within ").append(std::to_string(tree_.config.planner_max_depth));
      out.append(" moves (").append(std::to_string(plan.expanded)).append(" states expanded, ");
      out.append(std::to_string(plan.first_moves)).append(" moves could start) → WAIT");
      return;
    case Outcome::limit:
      out.append("; plan: none within ").append(std::to_string(tree_.config.planner_max_expansions));
      out += " expanded states → WAIT";
      return;
    case Outcome::no_goal: out += "; no goal → WAIT"; return;
  }
}

}  // namespace aura::hybrid_bt
