// The skill gates (aura/task/skill_gates.hpp) on tasks/hand_layup over snapshot JSON: each
// gate in order, and the text a refusal carries.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "aura/task/loader.hpp"
#include "aura/task/skill_gates.hpp"

using aura::task::Gate;
using nlohmann::json;

namespace {

const aura::task::Task& hand_layup() {
  static const aura::task::Task task = aura::task::load_task(AURA_SOURCE_DIR "/tasks/hand_layup");
  return task;
}

json idle_world() {
  return {{"t", 1.0},
          {"state", {{"resin_added", false}, {"consolidated", false}}},
          {"objects",
           {{"resin_bottle", {{"location", "storage_area"}}},
            {"roller", {{"location", "storage_area"}}},
            {"hardener_bottle", {{"location", "storage_area"}}}}},
          {"robot", {{"status", "idle"}}},
          {"steps", {{"place_cup_on_scale", "completed"}}},
          {"extensions", {{"skills", json::object()}}}};
}

aura::task::SkillGates check(const std::string& id, const json& world, const aura::task::GatePolicy& policy = {}) {
  const auto& task = hand_layup();
  const aura::task::Skill& skill = *task.find_skill(id);
  const aura::task::SnapshotView view(world);
  // The result points into the active_work evaluation and the touched objects: both must
  // outlive it.
  static std::optional<aura::task::Evaluation> cache;
  static std::vector<std::string> touched;
  cache.reset();
  touched = aura::task::touched_objects(task, skill);
  return aura::task::check_skill_gates(skill, {}, touched, policy, view, true, false, cache);
}

std::string why(const aura::task::SkillGates& gates, const aura::task::GatePolicy& policy = {}) {
  std::string out;
  aura::task::append_gate_failure(out, gates, policy);
  return out;
}

}  // namespace

TEST_CASE("the gates pass on an idle world whose facts meet the preconditions") {
  const auto gates = check("move_resin_to_workplace", idle_world());
  CHECK(gates.passed());
  CHECK(gates.preconditions.holds);
  CHECK(why(gates).empty());
}

TEST_CASE("each gate refuses with its reason, in order") {
  json world = idle_world();
  world["steps"] = json::object();
  auto gates = check("move_resin_to_workplace", world);
  CHECK(gates.failed == Gate::trigger);
  CHECK(why(gates) == "trigger place_cup_on_scale unknown");

  world = idle_world();
  world["robot"]["status"] = "busy";
  CHECK(why(check("move_resin_to_workplace", world)) == "robot.status == busy");

  world = idle_world();
  world["state"]["resin_added"] = true;
  gates = check("move_resin_to_workplace", world);
  CHECK(gates.failed == Gate::preconditions);
  // the facts read until the conjunction failed
  CHECK(why(gates) == "preconditions: resin_added == true");

  world = idle_world();
  world["extensions"]["skills"]["move_resin_to_workplace"] = {{"status", "running"}, {"runs", 1}};
  CHECK(check("move_resin_to_workplace", world).failed == Gate::running);
  world["extensions"]["skills"]["move_resin_to_workplace"] = {{"status", "failed"}, {"runs", 1}};
  CHECK(why(check("move_resin_to_workplace", world)) == "already ran (failed, 1 run)");
  // a second attempt allowed by the policy; a recovered run does not count
  aura::task::GatePolicy two;
  two.max_attempts = 2;
  CHECK(check("move_resin_to_workplace", world, two).passed());
  world["extensions"]["skills"]["move_resin_to_workplace"]["recovered"] = 1;
  CHECK(check("move_resin_to_workplace", world).passed());
}

TEST_CASE("human priority: a human holding a touched object, or the active_work condition") {
  const auto humans = aura::task::human_agents(hand_layup());
  REQUIRE(humans == std::vector<std::string>{"human"});
  aura::task::GatePolicy policy;
  policy.human_agents = &humans;
  json world = idle_world();
  world["objects"]["resin_bottle"]["held_by"] = "human";
  auto gates = check("move_resin_to_workplace", world, policy);
  CHECK(gates.failed == Gate::human);
  CHECK(why(gates, policy) == "human active: resin_bottle.held_by == human");
  policy.held_objects_block = false;
  CHECK(check("move_resin_to_workplace", world, policy).passed());

  auto work = aura::task::Expression::parse("consolidated == false");
  REQUIRE(work.bind(aura::task::TaskFieldTypes(hand_layup())).empty());
  policy.active_work = &work;
  gates = check("move_resin_to_workplace", world, policy);
  CHECK(gates.failed == Gate::human);
  CHECK(why(gates, policy) == "human active: consolidated == false (consolidated == false)");
}
