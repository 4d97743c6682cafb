// The affordance gate (config "affordance.gate"): a skill the affordance monitor's verdict
// (extensions.affordance) marks infeasible is refused by the gates with the monitor's
// reason in the trace, and left out of the model's candidates; on by default exactly when
// workflow_config enables an affordance monitor.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "auraplug/hybrid_bt/model_prompt.hpp"
#include "engine_support.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using engine_test::skill_status;
using engine_test::steps_done;
using json = nlohmann::json;

namespace {

// Two dispatch leaves eligible (a conflict) when nothing else refuses one of them.
const std::vector<json> kConflict = {
    steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}),
    {{"state", {{"resin_added", true}}}},
    {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
    skill_status("move_resin_to_workplace", "succeeded"),
};

// The monitor's evidence (auraplug/affordance/affordance.hpp, to_evidence()).
json verdict(bool hardener_feasible) {
  json feasible = json::array({"return_resin_to_storage"});
  json infeasible = json::object();
  if (hardener_feasible) feasible.push_back("move_hardener_to_workplace");
  else infeasible["move_hardener_to_workplace"] = json::array({"hardener_bottle held by operator"});
  return {{"extensions", {{"affordance", {{"feasible", feasible}, {"infeasible", infeasible}}}}}};
}

std::vector<json> with(json extra) {
  std::vector<json> out = kConflict;
  out.push_back(std::move(extra));
  return out;
}

std::string trace_line(const aura::hybrid_bt::Decision& decision, const std::string& label) {
  for (const auto& line : decision.trace)
    if (line.rfind(label + " ", 0) == 0) return line;
  return "";
}

}  // namespace

TEST_CASE("the affordance gate refuses an infeasible skill with the monitor's reason", "[engine][affordance]") {
  engine_test::FakeModel model;
  Engine engine(engine_test::tree(Mode::hybrid, {{"affordance", {{"gate", true}}}}), model.chat());
  REQUIRE(engine.tree().affordance_gate);

  SECTION("infeasible: refused, the other leaf dispatches alone") {
    const auto decision = engine.decide(engine_test::snapshot(with(verdict(false))));
    CHECK(trace_line(decision, "auto:move_hardener_to_workplace") ==
          "auto:move_hardener_to_workplace ✗ affordance: infeasible (hardener_bottle held by operator)");
    CHECK(trace_line(decision, "auto:return_resin_to_storage").find("affordance feasible") != std::string::npos);
    CHECK(decision.type == DecisionType::execute_action);
    CHECK(decision.action == "return_resin_to_storage");
    CHECK(model.requests.empty());
  }
  SECTION("feasible: allowed, so both are eligible (a conflict for the model)") {
    model.reply = [](const json&) { return engine_test::answer("EXECUTE_ACTION", "move_hardener_to_workplace"); };
    const auto decision = engine.decide(engine_test::snapshot(with(verdict(true))));
    CHECK(trace_line(decision, "auto:move_hardener_to_workplace").find("✓") != std::string::npos);
    CHECK(trace_line(decision, "auto:move_hardener_to_workplace").find("affordance feasible") != std::string::npos);
    REQUIRE(model.requests.size() == 1);
    CHECK(decision.action == "move_hardener_to_workplace");
  }
  SECTION("no verdict yet: the gate does not refuse") {
    model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr); };
    const auto decision = engine.decide(engine_test::snapshot(kConflict));
    CHECK(trace_line(decision, "auto:move_hardener_to_workplace").find("no affordance verdict yet") != std::string::npos);
    CHECK(model.requests.size() == 1);
  }
}

TEST_CASE("the affordance gate off: the monitor's verdict is not read", "[engine][affordance]") {
  engine_test::FakeModel model;
  model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr); };
  Engine engine(engine_test::tree(Mode::hybrid, {{"affordance", {{"gate", false}}}}), model.chat());
  const auto decision = engine.decide(engine_test::snapshot(with(verdict(false))));
  CHECK(trace_line(decision, "auto:move_hardener_to_workplace").find("✓") != std::string::npos);
  CHECK(trace_line(decision, "auto:move_hardener_to_workplace").find("affordance") == std::string::npos);
  CHECK(model.requests.size() == 1);  // still a conflict
}

TEST_CASE("the model's candidates leave out what the affordance monitor marks infeasible", "[engine][affordance][model]") {
  auto ids = [](const json& request) {
    std::vector<std::string> out;
    const json user = json::parse(request["messages"][1]["content"].get<std::string>());
    for (const auto& c : user["candidates"]) out.push_back(c["id"].get<std::string>());
    return out;
  };
  auto has = [](const std::vector<std::string>& v, const std::string& id) {
    return std::find(v.begin(), v.end(), id) != v.end();
  };
  for (const bool gate : {true, false}) {
    CAPTURE(gate);
    engine_test::FakeModel model;
    model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr); };
    Engine engine(engine_test::tree(Mode::llm_only, {{"affordance", {{"gate", gate}}}}), model.chat());
    engine.decide(engine_test::snapshot(with(verdict(false))));
    REQUIRE(model.requests.size() == 1);
    const auto candidates = ids(model.requests[0]);
    CHECK(has(candidates, "return_resin_to_storage"));
    CHECK(has(candidates, "move_hardener_to_workplace") == !gate);
  }
  SECTION("a situation built elsewhere is filtered by the prompt too") {
    const auto tree = engine_test::tree(Mode::hybrid, {{"affordance", {{"gate", true}}}});
    const json world = engine_test::snapshot(with(verdict(false)));
    const aura::hybrid_bt::SnapshotView view(world);
    aura::hybrid_bt::ModelSituation situation;
    situation.reason = aura::hybrid_bt::ModelReason::conflict;
    for (std::size_t i = 0; i < tree.skills.size(); ++i) situation.candidates.push_back(i);
    const json request = aura::hybrid_bt::build_model_request(tree, view, situation);
    const auto candidates = ids(request);
    CHECK_FALSE(has(candidates, "move_hardener_to_workplace"));
    CHECK(has(candidates, "return_resin_to_storage"));
    CHECK(candidates.size() + 1 == tree.skills.size());
  }
}

TEST_CASE("the affordance gate is on by default where the workflow enables the monitor", "[engine][affordance]") {
  const auto dir = std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";
  auto compile = [&](std::vector<std::string> overrides, json config) {
    aura::task::LoadOptions options;
    options.overrides = std::move(overrides);
    auto task = std::make_shared<const aura::task::Task>(aura::task::load_task(dir, options));
    return aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config(config, "test config"));
  };
  CHECK_FALSE(compile({}, json::object()).affordance_gate);  // shipped: the monitor is disabled
  CHECK(compile({"workflow_config.monitors.affordance.enabled=true"}, json::object()).affordance_gate);
  CHECK_FALSE(compile({"workflow_config.monitors.affordance.enabled=true"}, {{"affordance", {{"gate", false}}}}).affordance_gate);
  CHECK(compile({}, {{"affordance", {{"gate", true}}}}).affordance_gate);
  CHECK_THROWS_WITH(aura::hybrid_bt::parse_engine_config({{"affordance", {{"gate", "yes"}}}}, "test config"),
                    Catch::Contains("/affordance/gate"));
}
