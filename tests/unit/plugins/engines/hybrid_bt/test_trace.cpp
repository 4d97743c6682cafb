// The trace writer on its own: check values made by hand (no snapshot, no gates) render to
// the trace lines docs/decision-engine.md shows, so the wording lives in one place.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "auraplug/hybrid_bt/gates.hpp"
#include "auraplug/hybrid_bt/trace_writer.hpp"
#include "engine_support.hpp"

using aura::hybrid_bt::Gate;
using aura::hybrid_bt::GateResult;
using aura::hybrid_bt::Mode;
using aura::hybrid_bt::TraceWriter;

namespace {

const aura::hybrid_bt::SkillLeaf& move_resin(const aura::hybrid_bt::CompiledTree& tree) {
  const auto* leaf = tree.find_skill("move_resin_to_workplace");
  REQUIRE(leaf != nullptr);
  return *leaf;
}

}  // namespace

TEST_CASE("the writer renders a skill's gate values", "[engine][trace]") {
  const auto tree = engine_test::tree(Mode::hybrid);
  const auto& leaf = move_resin(tree);
  std::vector<std::string> trace;
  TraceWriter writer(tree, trace);

  GateResult pending;
  pending.leaf = &leaf;
  pending.failed = Gate::trigger;
  pending.step = "place_cup_on_scale";
  writer.skill(leaf, pending);  // no status: unknown

  GateResult ran = pending;
  ran.failed = Gate::already_ran;
  ran.run.status = "failed";
  ran.run.runs = 1;
  writer.skill(leaf, ran);
  ran.run.runs = 2;
  writer.skill(leaf, ran);

  GateResult passed;
  passed.leaf = &leaf;
  passed.robot_checked = true;
  passed.preconditions.holds = true;
  passed.preconditions.facts = {{"resin_bottle.location", aura::task::Value(std::string("storage_area"))},
                                {"resin_added", std::nullopt}};
  writer.skill(leaf, passed);

  REQUIRE(trace.size() == 4);
  CHECK(trace[0] == "auto:move_resin_to_workplace ✗ trigger place_cup_on_scale unknown");
  CHECK(trace[1] == "auto:move_resin_to_workplace ✗ already ran (failed, 1 run)");
  CHECK(trace[2] == "auto:move_resin_to_workplace ✗ already ran (failed, 2 runs)");
  CHECK(trace[3] ==
        "auto:move_resin_to_workplace ✓ trigger place_cup_on_scale done; robot idle; resin_bottle.location == storage_area; "
        "resin_added unknown");
}

TEST_CASE("the writer renders the branch and idle lines", "[engine][trace]") {
  const auto tree = engine_test::tree(Mode::hybrid);
  std::vector<std::string> trace;
  TraceWriter writer(tree, trace);
  writer.no_rules("safety");
  writer.dispatch_robot("");
  writer.conflict({tree.dispatch[1], tree.dispatch[2]});
  aura::hybrid_bt::ConfidenceCheck confidence;
  confidence.state = aura::hybrid_bt::ConfidenceCheck::State::high;
  confidence.confidence = 0.9;
  confidence.threshold = 0.5;
  aura::hybrid_bt::GoalCheck goal;  // no goal: no note
  writer.no_fallback("fallback:llm", confidence, &goal);
  aura::hybrid_bt::IdleCheck idle;
  idle.done_step = "end";
  idle.running = move_resin(tree).skill;
  writer.idle(idle);

  REQUIRE(trace.size() == 5);
  CHECK(trace[0] == "safety: no rules");
  CHECK(trace[1] == "dispatch ✗ robot.status == unknown");
  CHECK(trace[2] == "dispatch ✗ conflict: move_hardener_to_workplace, return_resin_to_storage eligible");
  CHECK(trace[3] ==
        "fallback:llm ✗ no conflict, no unhandled gesture or utterance, predicted_next_action_confidence == 0.90 >= 0.50");
  CHECK(trace[4] == "idle:wait ✓ steps.end == completed; move_resin_to_workplace still running");
}
