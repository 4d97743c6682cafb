// bt-only is a pure function of the snapshot: a recorded hand-layup episode gives
// byte-identical decisions across runs, in any order, on fresh engines.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "engine_support.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using json = nlohmann::json;

namespace {

// What the operator does, by time (s).
std::multimap<double, json> operator_script() {
  return {
      {2.0, {{"steps", {{"start", "completed"}, {"place_cup_on_scale", "in_progress"}}}}},
      {5.0, {{"steps", {{"place_cup_on_scale", "completed"}}}}},
      {20.0, {{"steps", {{"add_resin", "in_progress"}}}, {"objects", {{"resin_bottle", {{"location", "human"}}}}}}},
      {26.0, {{"steps", {{"add_resin", "completed"}}}, {"state", {{"resin_added", true}}},
              {"objects", {{"resin_bottle", {{"location", "workplace"}}}}}}},
      {30.0, {{"events", {{{"type", "gesture"}, {"gesture", "Open_Palm"}}}}}},
      {33.0, {{"events", {{{"type", "utterance"}, {"text", "is the scale tared?"}}}}}},
      {44.0, {{"steps", {{"add_hardener", "completed"}}}, {"state", {{"hardener_added", true}}}}},
      {60.0, {{"steps", {{"mix_resin", "in_progress"}}}}},
      {130.0, {{"steps", {{"mix_resin", "completed"}, {"place_layers", "in_progress"}}}, {"state", {{"current_phase", "layup"}}}}},
      {140.0, {{"state", {{"layers_placed", 2}}}}},
      {150.0, {{"state", {{"layers_placed", 4}}}, {"steps", {{"place_layers", "completed"}}}}},
      {200.0, {{"steps", {{"task_complete", "completed"}}}}},
  };
}

struct Tick {
  json snapshot;
  std::string decision;  // JSON text
};

// Runs the closed loop once: operator script, engine, and a runtime that marks the robot
// busy at dispatch and applies the skill's effects after its estimated duration.
std::vector<Tick> record_episode() {
  const auto task = engine_test::hand_layup();
  Engine engine(engine_test::tree(Mode::bt_only));
  engine_test::World world;
  const auto script = operator_script();
  struct Run {
    std::string skill;
    double ends = 0.0;
    int runs = 0;
  };
  std::optional<Run> running;
  std::map<std::string, int> runs;
  std::vector<Tick> ticks;
  for (int step = 0; step <= 210; ++step) {
    const double t = step;
    auto [first, last] = script.equal_range(t);
    for (auto it = first; it != last; ++it) world.patch(it->second, "intent");
    if (running && t >= running->ends) {
      world.model().submit(aura::world::skill_effects_evidence(world.model(), *task->find_skill(running->skill), t));
      world.patch({{"robot", {{"status", "idle"}}},
                   {"extensions", {{"skills", {{running->skill, {{"status", "succeeded"}, {"runs", running->runs}}}}}}}},
                  "runtime");
      running.reset();
    }
    json snapshot = world.commit(t);
    const auto decision = engine.decide(snapshot);
    const json out = decision.to_json(true);
    ticks.push_back({snapshot, out.dump()});
    world.record(out);
    if (decision.type == DecisionType::execute_action) {
      const int n = ++runs[decision.action];
      running = Run{decision.action, t + task->find_skill(decision.action)->estimated_duration_s, n};
      world.patch({{"robot", {{"status", "busy"}}},
                   {"extensions", {{"skills", {{decision.action, {{"status", "running"}, {"runs", n}}}}}}}},
                  "runtime");
    }
  }
  return ticks;
}

}  // namespace

TEST_CASE("bt-only decisions over a recorded episode are identical across runs", "[engine][determinism]") {
  const std::vector<Tick> recorded = record_episode();
  REQUIRE(recorded.size() == 211);

  // The episode exercised the tree: the four paper interventions in order, the reactive
  // gesture, the clarifying question for an unhandled utterance, the timer, completion.
  std::vector<std::string> executed;
  std::map<std::string, int> sources;
  for (const auto& tick : recorded) {
    const json d = json::parse(tick.decision);
    ++sources[d["source"].get<std::string>()];
    if (d["type"] == "EXECUTE_ACTION") executed.push_back(d["action"]);
  }
  CHECK(executed == std::vector<std::string>{"move_resin_to_workplace", "move_hardener_to_workplace",
                                             "return_resin_to_storage", "consolidate_with_roller_force"});
  CHECK(sources["reactive:help_gesture"] == 1);
  CHECK(sources["fallback:ask_human"] == 1);
  CHECK(sources["reactive:mix_reminder"] == 2);  // t = 60 and t = 120 while mixing
  CHECK(sources["idle:complete"] > 0);

  SECTION("a fresh engine over the recorded snapshots") {
    Engine engine(engine_test::tree(Mode::bt_only));
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      INFO("tick " << i);
      CHECK(engine.decide(recorded[i].snapshot).to_json(true).dump() == recorded[i].decision);
    }
  }
  SECTION("in reverse order, after a reset in the middle") {
    Engine engine(engine_test::tree(Mode::bt_only));
    for (std::size_t i = recorded.size(); i-- > 0;) {
      if (i == recorded.size() / 2) engine.reset();
      INFO("tick " << i);
      CHECK(engine.decide(recorded[i].snapshot).to_json(true).dump() == recorded[i].decision);
    }
  }
  SECTION("a second closed-loop run") {
    const std::vector<Tick> again = record_episode();
    REQUIRE(again.size() == recorded.size());
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      INFO("tick " << i);
      CHECK(again[i].decision == recorded[i].decision);
      CHECK(again[i].snapshot == recorded[i].snapshot);
    }
  }
}
