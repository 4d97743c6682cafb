// tick.hpp (private to the engine) -- one tick of the compiled tree over one snapshot.
//
// Engine::decide() runs one Tick. It walks the root selector's branches in priority order
// (tree.hpp); each leaf gets its check's value from Gates, acts on it and hands it to the
// TraceWriter, which alone renders the trace. decide() is the one place that writes the
// decision's fields. When the tick ends, the nodes it visited follow from the tree's
// structure and where it stopped (CompiledTree::nodes_visited). The model path (the
// fallback's and llm-only's) is in tick_model.cpp.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/decision.hpp"
#include "auraplug/hybrid_bt/engine.hpp"
#include "auraplug/hybrid_bt/gates.hpp"
#include "auraplug/hybrid_bt/model_prompt.hpp"
#include "auraplug/hybrid_bt/planner.hpp"
#include "auraplug/hybrid_bt/snapshot_view.hpp"
#include "auraplug/hybrid_bt/trace_writer.hpp"
#include "auraplug/hybrid_bt/tree.hpp"

namespace aura::hybrid_bt {

// What the engine keeps between ticks (engine.hpp, "Timers" and the goal-driven fallback).
struct TickMemory {
  std::map<std::string, double>& timers;   // timer rule id -> time it last fired (s)
  std::uint64_t& model_calls;
  std::optional<double>& goal_asked_t;     // t of the last goal-driven model call
  bool& goal_model_failed;                 // that call failed: the planner decides until the next
};

class Tick {
 public:
  Tick(const CompiledTree& tree, const Planner& planner, const SnapshotView& view, const ModelChat& chat, TickMemory memory,
       Decision& out)
      : tree_(tree), planner_(planner), view_(view), chat_(chat), memory_(memory), out_(out), gates_(tree, view), writer_(tree, out.trace),
        handled_(view.events().size(), false) {}

  void run();  // fills the decision, its trace and nodes_visited

 private:
  bool safety();
  bool reactive();
  bool mapped_phrase();  // the action_mapping leaf (interruption.hpp)
  std::vector<std::size_t> dispatch();  // the eligible dispatch leaves
  bool fallback(const std::vector<std::size_t>& eligible);
  void idle();

  // tick_model.cpp
  std::optional<ModelSituation> situation(const std::vector<std::size_t>& eligible, ConfidenceCheck& confidence,
                                          GoalCheck* goal);
  std::optional<ModelSituation> unhandled_event(std::string_view type, ModelReason reason) const;
  std::string clarifying_question(const ModelSituation& situation) const;
  // tick_dialogue.cpp: an utterance of this cycle that answers the open question
  // (extensions.dialogue) by naming one candidate; decided when found.
  bool dialogue_answer(const ModelSituation& situation);
  // Hybrid mode: otherwise the first utterance of this cycle, while the question is open,
  // becomes `situation.answer` (and its detail) for the model; false when there is none.
  bool free_answer(ModelSituation& situation);
  void llm_only();
  void ask_model(const ModelSituation& situation, std::string_view label);
  void run_answer(const ModelSituation& situation, const ModelAnswer& answer, std::string_view label);
  void refuse(std::string_view label, const ModelSituation& situation, const std::string& reason);
  // No answer (no service, the call failed): refused, or the planner's move for the goal.
  void no_answer(std::string_view label, const ModelSituation& situation, const std::string& reason);
  std::optional<task::Skill> instantiate(const task::Skill& skill, const nlohmann::json& parameters, std::string& why) const;

  // tick_planner.cpp: the goal's moves by the planner; note: why not the model ("" = none).
  bool planner_on() const;
  void plan_goal(std::string_view note);
  // Why the planner refuses `move` ("" = it may lead to the goal).
  std::string referee(const task::Skill& move) const;
  bool first_move_ok(const GroundAction& action);

  // The decision's fields; `skill` and `target` for EXECUTE_ACTION.
  void decide(DecisionType type, std::string source, std::string message, double confidence,
              const task::Skill* skill = nullptr, const nlohmann::json* target = nullptr);

  const CompiledTree& tree_;
  const Planner& planner_;
  const SnapshotView& view_;
  const ModelChat& chat_;
  TickMemory memory_;
  Decision& out_;
  Gates gates_;
  TraceWriter writer_;
  std::vector<bool> handled_;  // cycle events a reactive rule consumed
  TickPath path_;
};

}  // namespace aura::hybrid_bt
