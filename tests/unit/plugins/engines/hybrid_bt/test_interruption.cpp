// The person's requests and interruption (auraplug/hybrid_bt/interruption.hpp): an
// utterance naming an action_mapping phrase runs the mapped skill from the reactive
// branch, and a reactive decision interrupts a running interruptible skill of lower
// priority (its decision names the run in "interrupts"), never a non-interruptible one.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "auraplug/hybrid_bt/interruption.hpp"
#include "engine_support.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using aura::hybrid_bt::names_phrase;
using engine_test::steps_done;
using json = nlohmann::json;

namespace {

const json kCupPlaced = steps_done({"start", "place_cup_on_scale"});

json utterance(const std::string& text) { return {{"events", {{{"type", "utterance"}, {"text", text}}}}}; }

// The robot runs `skill`, started by `by` (what the runtime's ledger publishes).
json running(const std::string& skill, const std::string& by) {
  return {{"robot", {{"status", "busy"}}},
          {"extensions", {{"skills", {{skill, {{"status", "running"}, {"runs", 1}, {"started_by", by}}}}}}}};
}

bool trace_has(const aura::hybrid_bt::Decision& decision, const std::string& text) {
  for (const auto& line : decision.trace)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

std::string trace_text(const aura::hybrid_bt::Decision& decision) {
  std::string out;
  for (const auto& line : decision.trace) out += line + "\n";
  return out;
}

// The fixture task with move_resin_to_workplace's `interruptible` set, in a temp folder.
std::shared_ptr<const aura::task::Task> fixture_with_interruptible(bool interruptible) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("aura_interruptible_" + std::string(interruptible ? "true" : "false"));
  std::filesystem::remove_all(dir);
  std::filesystem::copy(engine_test::fixture_dir(), dir, std::filesystem::copy_options::recursive);
  json skills = json::parse(std::ifstream(dir / "robot_skills.json"));
  skills["skills"][0]["interruptible"] = interruptible;
  std::ofstream(dir / "robot_skills.json") << skills.dump(2);
  return std::make_shared<const aura::task::Task>(aura::task::load_task(dir));
}

aura::hybrid_bt::Decision decide(const std::shared_ptr<const aura::task::Task>& task, const std::vector<json>& patches) {
  Engine engine(aura::hybrid_bt::compile_tree(task, aura::hybrid_bt::parse_engine_config({{"mode", "hybrid"}}, "test")));
  engine_test::World world(*task);
  for (const auto& p : patches) world.patch(p);
  return engine.decide(world.commit(10.0));
}

}  // namespace

TEST_CASE("an action_mapping phrase names words in order, fillers between", "[engine][phrases]") {
  const std::vector<std::string> bring_resin = {"bring", "resin"};
  CHECK(names_phrase("Bring me the resin, please", bring_resin));
  CHECK(names_phrase("could you bring resin", bring_resin));
  CHECK(names_phrase("BRING THE RESIN", bring_resin));
  CHECK_FALSE(names_phrase("bring the red resin", bring_resin));  // "red" is no filler
  CHECK_FALSE(names_phrase("resin, bring it", bring_resin));      // order matters
  CHECK_FALSE(names_phrase("bringing resin", bring_resin));       // whole words
  CHECK_FALSE(names_phrase("bring the resins", bring_resin));
  const auto tree = engine_test::tree(Mode::hybrid);
  REQUIRE(tree.phrases.size() == 1);  // the fixture maps bring_resin
  CHECK(tree.phrases[0].key == "bring_resin");
  CHECK(tree.skills[tree.phrases[0].skill].skill->id == "move_resin_to_workplace");
}

TEST_CASE("an utterance naming an action_mapping phrase runs the mapped skill", "[engine][phrases]") {
  engine_test::FakeModel model;  // any model call throws: the phrase needs none
  Engine engine(engine_test::tree(Mode::hybrid), model.chat());
  SECTION("gates pass: EXECUTE_ACTION from the reactive branch") {
    const auto decision = engine.decide(engine_test::snapshot({kCupPlaced, utterance("Bring me the resin, please")}));
    INFO(trace_text(decision));
    CHECK(decision.type == DecisionType::execute_action);
    CHECK(decision.action == "move_resin_to_workplace");
    CHECK(decision.source == "reactive:action_mapping");
    CHECK(trace_has(decision, "reactive:action_mapping ✓ utterance \"Bring me the resin, please\" names bring_resin; "
                              "move_resin_to_workplace ✓"));
    CHECK(decision.interrupts.empty());
  }
  SECTION("without the utterance the same skill comes from dispatch") {
    const auto decision = engine.decide(engine_test::snapshot({kCupPlaced}));
    CHECK(decision.source == "auto:move_resin_to_workplace");
    CHECK(trace_has(decision, "reactive:action_mapping ✗ no unhandled utterance naming an action_mapping phrase"));
  }
  SECTION("gates fail: refused with the reason, and the utterance is not the model's") {
    const auto decision = engine.decide(engine_test::snapshot({utterance("bring the resin")}));
    INFO(trace_text(decision));
    CHECK(decision.type == DecisionType::wait);
    CHECK(trace_has(decision, "reactive:action_mapping ✗ utterance \"bring the resin\" names bring_resin; "
                              "move_resin_to_workplace ✗ trigger place_cup_on_scale"));
    CHECK(model.requests.empty());
  }
  SECTION("an utterance a rule consumed is not matched again") {
    model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr); };
    const auto decision = engine.decide(engine_test::snapshot({kCupPlaced, utterance("stop, bring the resin")}));
    CHECK(decision.source == "reactive:stop_request");
  }
}

TEST_CASE("a reactive rule interrupts an interruptible skill, not a non-interruptible one", "[engine][interruptible]") {
  const std::vector<json> roller_asked_while_resin_runs = {
      kCupPlaced, running("move_resin_to_workplace", "auto:move_resin_to_workplace"), utterance("the roller, please")};
  SECTION("interruptible: the rule's skill starts and names the run it interrupts") {
    const auto decision = decide(fixture_with_interruptible(true), roller_asked_while_resin_runs);
    INFO(trace_text(decision));
    CHECK(decision.type == DecisionType::execute_action);
    CHECK(decision.action == "hand_over_roller");
    CHECK(decision.source == "reactive:roller_request");
    CHECK(decision.interrupts == "move_resin_to_workplace");
    CHECK(decision.to_json(false)["interrupts"] == "move_resin_to_workplace");
    CHECK(trace_has(decision, "hand_over_roller ✓ roller.location == tool_rack; interrupts move_resin_to_workplace "
                              "(interruptible, started by auto:move_resin_to_workplace) → EXECUTE_ACTION"));
  }
  SECTION("the loader reads interruptible: false, and true when absent") {
    const auto task = fixture_with_interruptible(false);
    CHECK_FALSE(aura::task::interruptible(*task, task->skills[0]));
    CHECK(aura::task::interruptible(*task, task->skills[1]));  // move_hardener_to_workplace does not say
  }
  SECTION("not interruptible: it finishes first") {
    const auto decision = decide(fixture_with_interruptible(false), roller_asked_while_resin_runs);
    INFO(trace_text(decision));
    CHECK(decision.type == DecisionType::wait);
    CHECK(decision.interrupts.empty());
    CHECK(trace_has(decision, "hand_over_roller ✗ robot.status == busy (running move_resin_to_workplace: not "
                              "interruptible: it finishes first)"));
  }
  SECTION("a run an operator started, or one a rule of higher priority started, is not interrupted") {
    for (const std::string by : {"operator", "reactive:roller_request"}) {
      CAPTURE(by);
      const auto decision = decide(fixture_with_interruptible(true),
                                   {kCupPlaced, running("move_hardener_to_workplace", by), utterance("roller")});
      CHECK(decision.type == DecisionType::wait);
      CHECK(decision.interrupts.empty());
    }
  }
  SECTION("the person's phrase interrupts a dispatched run too") {
    const auto decision = decide(fixture_with_interruptible(true),
                                 {kCupPlaced, running("move_hardener_to_workplace", "auto:move_hardener_to_workplace"),
                                  utterance("bring me the resin")});
    INFO(trace_text(decision));
    CHECK(decision.source == "reactive:action_mapping");
    CHECK(decision.action == "move_resin_to_workplace");
    CHECK(decision.interrupts == "move_hardener_to_workplace");
  }
}
