// Table-driven branch tests over hand-layup snapshots: every branch of the tree fires and
// every principle of paper §3.5.3 holds (safety first, human priority unless asked, DAG
// dependencies, no repetition), in hybrid and bt-only modes.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "engine_support.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using engine_test::skill_status;
using engine_test::steps_done;
using json = nlohmann::json;

namespace {

struct Case {
  std::string name;
  std::vector<json> patches;
  double t = 10.0;
  DecisionType type;
  std::string action;  // "" = null
  std::string source;
  std::vector<std::string> trace;  // each must appear as a substring of some trace line
  bool model_called = false;       // hybrid: the fallback asked the model
};

const json kCupPlaced = steps_done({"start", "place_cup_on_scale"});
// Resin poured, hardener poured: the hardener is still in storage and the resin bottle on
// the table, so move_hardener_to_workplace and return_resin_to_storage are both eligible.
const std::vector<json> kConflict = {
    steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}),
    {{"state", {{"resin_added", true}}}},
    {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
    skill_status("move_resin_to_workplace", "succeeded"),
};

const json kRobotBusy = {{"robot", {{"status", "busy"}}}};
json gesture(const std::string& name) { return {{"events", {{{"type", "gesture"}, {"gesture", name}}}}}; }
json utterance(const std::string& text) { return {{"events", {{{"type", "utterance"}, {"text", text}}}}}; }

bool trace_has(const aura::hybrid_bt::Decision& decision, const std::string& text) {
  for (const auto& line : decision.trace)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

std::string trace_text(const aura::hybrid_bt::Decision& decision) {
  std::string out;
  for (const auto& line : decision.trace) out += "  " + line + "\n";
  return out;
}

const std::vector<Case>& hybrid_cases() {
  static const std::vector<Case> cases = {
      {"idle at the start: nothing is due", {}, 10.0, DecisionType::wait, "", "idle:wait",
       {"auto:move_resin_to_workplace ✗ trigger place_cup_on_scale pending", "fallback:llm ✗ no conflict", "idle:wait ✓"}},
      {"dispatch: trigger done and preconditions hold", {kCupPlaced}, 10.0, DecisionType::execute_action,
       "move_resin_to_workplace", "auto:move_resin_to_workplace",
       {"auto:move_resin_to_workplace ✓ trigger place_cup_on_scale done; resin_bottle.location == storage_area; resin_added == false",
        "auto:move_hardener_to_workplace ✗ trigger add_resin pending"}},
      {"safety overrides an eligible skill", {kCupPlaced, {{"state", {{"ppe_compliant", false}}}}}, 10.0, DecisionType::abort,
       "", "safety:ppe", {"safety:ppe ✓ ppe_compliant == false → ABORT"}},
      {"safety rule over two fields", {kCupPlaced, kRobotBusy, {{"state", {{"human_in_robot_zone", true}}}}}, 10.0,
       DecisionType::abort, "", "safety:person_in_reach",
       {"safety:ppe ✗ ppe_compliant == true", "safety:person_in_reach ✓ human_in_robot_zone == true; robot.status == busy"}},
      {"safety overrides a reactive rule", {gesture("Open_Palm"), {{"state", {{"ppe_compliant", false}}}}}, 10.0,
       DecisionType::abort, "", "safety:ppe", {"safety:ppe ✓"}},
      {"a busy robot gives WAIT", {kCupPlaced, kRobotBusy}, 10.0, DecisionType::wait, "", "idle:wait",
       {"dispatch ✗ robot.status == busy"}},
      {"a robot in error gives WAIT", {kCupPlaced, {{"robot", {{"status", "error"}}}}}, 10.0, DecisionType::wait, "",
       "idle:wait", {"dispatch ✗ robot.status == error"}},
      {"no repetition: a running skill is not started again",
       {kCupPlaced, skill_status("move_resin_to_workplace", "running")}, 10.0, DecisionType::wait, "", "idle:wait",
       {"auto:move_resin_to_workplace ✗ running"}},
      {"no repetition: a succeeded skill is not started again",
       {kCupPlaced, skill_status("move_resin_to_workplace", "succeeded")}, 10.0, DecisionType::wait, "", "idle:wait",
       {"auto:move_resin_to_workplace ✗ already ran (succeeded, 1 run)"}},
      {"no repetition: a failed skill has used its one attempt",
       {kCupPlaced, skill_status("move_resin_to_workplace", "failed")}, 10.0, DecisionType::wait, "", "idle:wait",
       {"auto:move_resin_to_workplace ✗ already ran (failed, 1 run)"}},
      {"DAG dependencies: preconditions alone are not enough",
       {{{"state", {{"resin_added", true}}}}, {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}}}, 10.0,
       DecisionType::wait, "", "idle:wait", {"auto:return_resin_to_storage ✗ trigger add_hardener pending"}},
      {"preconditions: a false precondition names the facts it read",
       {kCupPlaced, {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}}}, 10.0, DecisionType::wait, "",
       "idle:wait", {"auto:move_resin_to_workplace ✗ preconditions: resin_bottle.location == workplace"}},
      {"two eligible skills: the conflict goes to the model", kConflict, 10.0, DecisionType::execute_action,
       "return_resin_to_storage", "fallback:llm",
       {"dispatch ✗ conflict: move_hardener_to_workplace, return_resin_to_storage eligible",
        "fallback:llm ✓ conflict", "model → EXECUTE_ACTION return_resin_to_storage (0.80)"},
       true},
      {"human priority: a skill touching what the human holds waits",
       {steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener", "mix_resin", "place_layers"}),
        {{"state", {{"layers_placed", 4}}}}, {{"objects", {{"roller", {{"location", "human"}}}}}},
        skill_status("move_resin_to_workplace", "succeeded"), skill_status("move_hardener_to_workplace", "succeeded"),
        skill_status("return_resin_to_storage", "succeeded")},
       10.0, DecisionType::wait, "", "idle:wait",
       {"auto:consolidate_with_roller_force ✗ human active: roller.location == human"}},
      {"reactive gesture beats an eligible skill", {kCupPlaced, gesture("Open_Palm")}, 10.0, DecisionType::ask_human, "",
       "reactive:help_gesture", {"reactive:help_gesture ✓ gesture Open_Palm → ASK_HUMAN"}},
      {"reactive utterance runs a requested skill", {utterance("Could you hand me the Roller, please?")}, 10.0,
       DecisionType::execute_action, "hand_over_roller", "reactive:roller_request",
       {"reactive:roller_request ✓ utterance \"Could you hand me the Roller, please?\"; hand_over_roller ✓ robot idle; roller.location == tool_rack"}},
      {"reactive utterance matches whole words only", {kCupPlaced, utterance("the rollers are dirty")}, 10.0,
       DecisionType::execute_action, "move_resin_to_workplace", "auto:move_resin_to_workplace",
       {"reactive:roller_request ✗ no utterance containing roller|rolling tool"}},
      {"reactive stop holds back dispatch", {kCupPlaced, utterance("stop")}, 10.0, DecisionType::wait, "",
       "reactive:stop_request", {"reactive:stop_request ✓ utterance \"stop\" → WAIT"}},
      {"a requested skill still respects a busy robot",
       {utterance("roller please"), kRobotBusy}, 10.0, DecisionType::wait, "", "idle:wait",
       {"reactive:roller_request ✗ utterance \"roller please\"; hand_over_roller ✗ robot.status == busy"}},
      {"unhandled gesture goes to the model", {gesture("Thumb_Up")}, 10.0, DecisionType::speak, "", "fallback:llm",
       {"fallback:llm ✓ unhandled_gesture (gesture \"Thumb_Up\")"}, true},
      {"unhandled utterance goes to the model", {utterance("where is the brush?")}, 10.0, DecisionType::speak, "",
       "fallback:llm", {"fallback:llm ✓ unhandled_utterance (utterance \"where is the brush?\")"}, true},
      {"timer fires when due and its condition holds",
       {steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}), {{"steps", {{"mix_resin", "in_progress"}}}},
        skill_status("move_resin_to_workplace", "succeeded"), skill_status("move_hardener_to_workplace", "succeeded"),
        skill_status("return_resin_to_storage", "succeeded")},
       61.0, DecisionType::speak, "", "reactive:mix_reminder", {"reactive:mix_reminder ✓ timer due (t 61.00); steps.mix_resin == in_progress → SPEAK"}},
      {"timer not yet due", {{{"steps", {{"mix_resin", "in_progress"}}}}}, 30.0, DecisionType::wait, "", "idle:wait",
       {"reactive:mix_reminder ✗ timer next at 60.00 s (t 30.00)"}},
      {"timer due but its condition is false", {}, 61.0, DecisionType::wait, "", "idle:wait",
       {"reactive:mix_reminder ✗ timer due (t 61.00) but condition false: steps.mix_resin == pending"}},
      {"low intent confidence goes to the model",
       {{{"state", {{"predicted_next_action_confidence", 0.2}}}}}, 10.0, DecisionType::speak, "", "fallback:llm",
       {"fallback:llm ✓ low_confidence (predicted_next_action_confidence == 0.20 < 0.50)"}, true},
      {"terminal step completed: COMPLETE_TASK", {steps_done({"task_complete"})}, 10.0, DecisionType::complete_task, "",
       "idle:complete", {"idle:complete ✓ steps.task_complete == completed → COMPLETE_TASK"}},
  };
  return cases;
}

}  // namespace

TEST_CASE("hybrid: every branch fires and every principle holds", "[engine][branches]") {
  for (const auto& c : hybrid_cases()) {
    DYNAMIC_SECTION(c.name) {
      engine_test::FakeModel model;
      model.reply = [](const json& request) {
        const auto user = json::parse(request["messages"][1]["content"].get<std::string>());
        if (user["situation"]["why"] == "conflict") return engine_test::answer("EXECUTE_ACTION", "return_resin_to_storage");
        return engine_test::answer("SPEAK", nullptr, "Noted.");
      };
      std::vector<json> patches = c.patches;
      // The low-confidence case needs an intent report; the source must be "intent".
      engine_test::World world;
      for (const auto& p : patches) {
        const bool intent = p.contains("state") && p["state"].contains("predicted_next_action_confidence");
        world.patch(p, intent ? "intent" : "test");
      }
      const json snap = world.commit(c.t);
      Engine engine(engine_test::tree(Mode::hybrid), model.chat());
      const auto decision = engine.decide(snap);
      INFO("trace:\n" << trace_text(decision));
      CHECK(decision.type == c.type);
      CHECK(decision.action == c.action);
      CHECK(decision.source == c.source);
      for (const auto& line : c.trace) CHECK(trace_has(decision, line));
      CHECK((model.requests.size() == 1) == c.model_called);
      CHECK(decision.nodes_visited >= 3);
      CHECK(decision.nodes_visited <= engine.tree().node_count());
    }
  }
}

TEST_CASE("bt-only: the fallback becomes a clarifying question", "[engine][branches]") {
  Engine engine(engine_test::tree(Mode::bt_only));  // no model at all
  SECTION("conflict") {
    const auto decision = engine.decide(engine_test::snapshot(kConflict));
    CHECK(decision.type == DecisionType::ask_human);
    CHECK(decision.source == "fallback:ask_human");
    CHECK(decision.message.find("move_hardener_to_workplace") != std::string::npos);
    CHECK(decision.message.find("return_resin_to_storage") != std::string::npos);
    CHECK(trace_has(decision, "fallback:ask_human ✓ conflict"));
  }
  SECTION("unhandled utterance") {
    const auto decision = engine.decide(engine_test::snapshot({utterance("where is the brush?")}));
    CHECK(decision.type == DecisionType::ask_human);
    CHECK(decision.message == "I heard \"where is the brush?\". What should I do?");
  }
  SECTION("unhandled gesture") {
    const auto decision = engine.decide(engine_test::snapshot({gesture("Victory")}));
    CHECK(decision.type == DecisionType::ask_human);
    CHECK(decision.message.find("Victory") != std::string::npos);
  }
  SECTION("dispatch is unchanged") {
    const auto decision = engine.decide(engine_test::snapshot({kCupPlaced}));
    CHECK(decision.type == DecisionType::execute_action);
    CHECK(decision.action == "move_resin_to_workplace");
    REQUIRE(decision.target.is_object());
    CHECK(decision.target["destination"] == "workplace");
    CHECK(decision.target["item"] == "resin_bottle");
  }
}

TEST_CASE("a timer fires once per period while the engine keeps its memory", "[engine][timers]") {
  Engine engine(engine_test::tree(Mode::hybrid));
  const json mixing = {{"steps", {{"mix_resin", "in_progress"}}}};
  CHECK(engine.decide(engine_test::snapshot({mixing}, 61.0)).type == DecisionType::speak);
  const auto again = engine.decide(engine_test::snapshot({mixing}, 70.0));
  CHECK(again.type == DecisionType::wait);
  CHECK(trace_has(again, "reactive:mix_reminder ✗ timer next at 121.00 s (t 70.00)"));
  CHECK(again.timers.at("mix_reminder") == 61.0);
  CHECK(engine.decide(engine_test::snapshot({mixing}, 121.0)).type == DecisionType::speak);
  engine.reset();
  CHECK(engine.decide(engine_test::snapshot({mixing}, 130.0)).type == DecisionType::speak);
}

TEST_CASE("bt-only timers come from the snapshot's last decision", "[engine][timers]") {
  Engine engine(engine_test::tree(Mode::bt_only));
  engine_test::World world;
  world.patch({{"steps", {{"mix_resin", "in_progress"}}}});
  const auto first = engine.decide(world.commit(61.0));
  REQUIRE(first.type == DecisionType::speak);
  world.record(first.to_json(true));
  const auto second = engine.decide(world.commit(70.0));
  CHECK(second.type == DecisionType::wait);
  // Without the recorded decision the same engine answers as if the timer never fired:
  // nothing is remembered inside it.
  CHECK(engine.decide(engine_test::snapshot({{{"steps", {{"mix_resin", "in_progress"}}}}}, 70.0)).type == DecisionType::speak);
}

TEST_CASE("an after_s timer fires once", "[engine][timers]") {
  auto task = std::make_shared<aura::task::Task>(*engine_test::hand_layup());
  aura::task::ReactiveRule welcome;
  welcome.id = "welcome";
  welcome.on = aura::task::ReactiveRule::Trigger::timer;
  welcome.after_s = 5.0;
  welcome.decision = "SPEAK";
  welcome.message = "Ready when you are.";
  task->profile.reactive_rules.push_back(welcome);
  Engine engine(aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::EngineConfig{}));
  CHECK(engine.decide(engine_test::snapshot({}, 4.0)).type == DecisionType::wait);
  const auto fired = engine.decide(engine_test::snapshot({}, 5.0));
  CHECK(fired.type == DecisionType::speak);
  CHECK(fired.message == "Ready when you are.");
  const auto later = engine.decide(engine_test::snapshot({}, 50.0));
  CHECK(later.type == DecisionType::wait);
  CHECK(trace_has(later, "reactive:welcome ✗ timer fired at 5.00 s"));
}

TEST_CASE("active_work condition holds back dispatch unless the human asks", "[engine][principles]") {
  const auto tree = engine_test::tree(Mode::hybrid, {{"active_work", {{"condition", "current_action == pouring_resin"}}}});
  Engine engine(tree);
  const json pouring = {{"state", {{"current_action", "pouring_resin"}}}};
  const auto held = engine.decide(engine_test::snapshot({kCupPlaced, pouring}));
  CHECK(held.type == DecisionType::wait);
  CHECK(trace_has(held, "auto:move_resin_to_workplace ✗ human active: current_action == pouring_resin (current_action == pouring_resin)"));
  const auto asked = engine.decide(engine_test::snapshot({kCupPlaced, pouring, utterance("roller")}));
  CHECK(asked.type == DecisionType::execute_action);
  CHECK(asked.action == "hand_over_roller");
  const auto free = engine.decide(engine_test::snapshot({kCupPlaced}));
  CHECK(free.action == "move_resin_to_workplace");
}

TEST_CASE("max_attempts lets a failed skill be retried", "[engine][principles]") {
  Engine engine(engine_test::tree(Mode::hybrid, {{"max_attempts", 2}}));
  const auto retry = engine.decide(engine_test::snapshot({kCupPlaced, skill_status("move_resin_to_workplace", "failed", 1)}));
  CHECK(retry.action == "move_resin_to_workplace");
  const auto done = engine.decide(engine_test::snapshot({kCupPlaced, skill_status("move_resin_to_workplace", "failed", 2)}));
  CHECK(done.type == DecisionType::wait);
  const auto succeeded = engine.decide(engine_test::snapshot({kCupPlaced, skill_status("move_resin_to_workplace", "succeeded", 1)}));
  CHECK(succeeded.type == DecisionType::wait);
}

TEST_CASE("a failed run that a recovery forgave does not count against max_attempts", "[engine][principles]") {
  Engine engine(engine_test::tree(Mode::hybrid));
  json recovered = skill_status("move_resin_to_workplace", "failed", 1);
  recovered["extensions"]["skills"]["move_resin_to_workplace"]["recovered"] = 1;
  const auto retry = engine.decide(engine_test::snapshot({kCupPlaced, recovered}));
  CHECK(retry.action == "move_resin_to_workplace");
  // A second failure after it counts again.
  recovered["extensions"]["skills"]["move_resin_to_workplace"]["runs"] = 2;
  const auto done = engine.decide(engine_test::snapshot({kCupPlaced, recovered}));
  CHECK(done.type == DecisionType::wait);
  CHECK(trace_has(done, "already ran (failed, 2 runs)"));
}

TEST_CASE("low confidence needs a report from the intent source", "[engine][branches]") {
  Engine engine(engine_test::tree(Mode::hybrid));
  // The schema default (0) without any intent report is no estimate: no model call.
  const auto decision = engine.decide(engine_test::snapshot({}));
  CHECK(decision.type == DecisionType::wait);
  CHECK(trace_has(decision, "no predicted_next_action_confidence reported by intent"));
  engine_test::World world;
  world.patch({{"state", {{"predicted_next_action_confidence", 0.9}}}}, "intent");
  const auto confident = engine.decide(world.commit(3.0));
  CHECK(confident.type == DecisionType::wait);
  CHECK(trace_has(confident, "predicted_next_action_confidence == 0.90 >= 0.50"));
}

TEST_CASE("decision JSON has the plugin.h shape", "[engine]") {
  Engine engine(engine_test::tree(Mode::hybrid));
  const json out = engine.decide(engine_test::snapshot({kCupPlaced})).to_json(engine.tree().has_timers);
  CHECK(out["type"] == "EXECUTE_ACTION");
  CHECK(out["action"] == "move_resin_to_workplace");
  CHECK(out["target"] == json({{"item", "resin_bottle"}, {"destination", "workplace"}}));
  CHECK(out["confidence"] == 1.0);
  CHECK(out["trace"].is_array());
  CHECK(out["timers"].is_object());
  const json wait = engine.decide(engine_test::snapshot({})).to_json(false);
  CHECK(wait["action"].is_null());
  CHECK(wait["target"].is_null());
  CHECK_FALSE(wait.contains("timers"));
}
