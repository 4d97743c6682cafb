// The affordance assessment on the shipped hand_layup task, over snapshots of a real world
// model: every reason a skill is not feasible, and the merge-safe evidence.
#include <catch2/catch.hpp>

#include <algorithm>

#include "auraplug/affordance/affordance.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"
#include "aura/world/world_model.hpp"

using aura::affordance::assess;

namespace {

const aura::task::Task& task() {
  static const aura::task::Task t = aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup");
  return t;
}

// A snapshot after applying `patch` to the initial world.
nlohmann::json snapshot(const nlohmann::json& patch) {
  aura::world::WorldModel model(aura::world::world_spec_from_task(task()));
  aura::world::Evidence e;
  e.source = "runtime";
  e.patch = patch;
  const auto result = model.apply(e);
  REQUIRE(result.rejections.empty());
  model.commit_cycle(1, 1.0);
  return model.snapshot()->json();
}

const aura::affordance::SkillAffordance& of(const std::vector<aura::affordance::SkillAffordance>& all,
                                            const std::string& id) {
  const auto it = std::find_if(all.begin(), all.end(), [&](const auto& a) { return a.skill == id; });
  REQUIRE(it != all.end());
  return *it;
}

bool has(const aura::affordance::SkillAffordance& a, const std::string& text) {
  return std::any_of(a.reasons.begin(), a.reasons.end(), [&](const std::string& r) { return r.find(text) != std::string::npos; });
}

}  // namespace

TEST_CASE("a skill is feasible once its trigger step is done, the robot idle and its object in reach") {
  const auto config = aura::affordance::parse_config(nlohmann::json::object(), task());
  const auto before = assess(task(), config, snapshot(nlohmann::json::object()));
  REQUIRE(before.size() == task().skills.size());
  const auto& waiting = of(before, "move_resin_to_workplace");
  CHECK_FALSE(waiting.feasible());
  CHECK(waiting.reasons == std::vector<std::string>{"step place_cup_on_scale pending"});
  // On request skills without preconditions are feasible from the start.
  CHECK(of(before, "open_gripper").feasible());

  const auto after = assess(task(), config, snapshot({{"steps", {{"place_cup_on_scale", "completed"}}}}));
  CHECK(of(after, "move_resin_to_workplace").feasible());
  // Its precondition reads resin_bottle.location == storage_area: the return trip is not.
  const auto& back = of(after, "return_resin_to_storage");
  CHECK(has(back, "precondition false: "));
  CHECK(has(back, "(read resin_bottle.location == storage_area"));
}

TEST_CASE("robot busy, prior runs, a human holding the object and reach are all reported") {
  auto config = aura::affordance::parse_config({{"reachable_regions", {"workplace"}}}, task());
  const auto all = assess(task(), config,
                          snapshot({{"steps", {{"place_cup_on_scale", "completed"}}},
                                    {"robot", {{"status", "busy"}}},
                                    {"objects", {{"hardener_bottle", {{"location", "human"}}}}},
                                    {"extensions", {{"skills", {{"clean_table", {{"status", "failed"}, {"runs", 1}}}}}}}}));
  const auto& resin = of(all, "move_resin_to_workplace");
  CHECK(has(resin, "robot busy"));
  CHECK(has(resin, "resin_bottle at storage_area is out of reach"));
  CHECK(has(of(all, "move_hardener_to_workplace"), "hardener_bottle held by human"));
  CHECK(has(of(all, "clean_table"), "already ran (failed, 1 runs)"));
  config.max_attempts = 2;
  const auto retry = assess(task(), config, snapshot({{"extensions", {{"skills", {{"clean_table", {{"status", "failed"}, {"runs", 1}}}}}}}}));
  CHECK_FALSE(has(of(retry, "clean_table"), "already ran"));

  const auto unknown = assess(task(), config, snapshot({{"objects", {{"roller", {{"location", "unknown"}}}}}}));
  CHECK(has(of(unknown, "move_roller_to_workplace"), "roller location unknown"));
}

TEST_CASE("the evidence lists feasible skills and nulls their old reasons") {
  const auto config = aura::affordance::parse_config(nlohmann::json::object(), task());
  const auto e = aura::affordance::to_evidence(assess(task(), config, snapshot({{"steps", {{"place_cup_on_scale", "completed"}}}})));
  const auto& a = e["extensions"]["affordance"];
  CHECK(std::find(a["feasible"].begin(), a["feasible"].end(), "move_resin_to_workplace") != a["feasible"].end());
  CHECK(a["infeasible"]["move_resin_to_workplace"].is_null());
  CHECK(a["infeasible"]["return_resin_to_storage"].is_array());
  CHECK_THROWS_WITH(aura::affordance::parse_config({{"reachable_regions", {"shelf"}}}, task()),
                    Catch::Matchers::Contains("/reachable_regions/0: found \"shelf\""));
}
