// The live scene (issue #20): the prog executor, loaded as a shared object through the real C
// ABI, checks a skill at its start against the static scene plus the objects the world
// model places (the test's host serves the world). A panel the person leaned between two
// taught positions (world evidence: panel.location == path) blocks the straight movej, so
// the skill is refused before the robot moves, naming the bodies and the clearance; with
// the panel aside the same program runs; with plan=true the planner routes round the
// panel, and the motion_planned event carries a path that an independent checker finds
// clear of it. Fixture: tests/fixtures/live_scene (collision_scene.json "objects").
#include <catch2/catch.hpp>

#include <aura/plugin.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "aura/action/collision.hpp"
#include "aura/action/kinematics.hpp"
#include "prog_harness.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
namespace act = aura::action;
using namespace prog_test;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/live_scene";

// The host serves a world with the panel where panel_at says.
struct TestHost : Host {
  std::string panel_at = "path";  // the world model's panel.location

  TestHost() : Host(task_json("live_scene", kTask, json::object())) {
    world = [this] {
      return json{{"objects", {{"panel", {{"class", "panel"}, {"location", panel_at}}}}},
                  {"agents", {{"robot", {{"kind", "robot"}}}, {"human", {{"kind", "human"}}}}}}
          .dump();
    };
  }
};

struct Plugin : Instance {
  explicit Plugin(TestHost& host)
      : Instance(host, json{{"evidence_rate_hz", 50}, {"initial_position", "left_of_shelf"}}.dump()) {}
  // Steps host time until the run ends; returns its state.
  std::int32_t run_to_end(TestHost& host, std::uint64_t run) {
    aura_run_status st{};
    for (int i = 0; i < 3000; ++i) {
      host.now += 50 * kMs;
      aura_status rc = AURA_OK;
      st = status(run, &rc);
      REQUIRE(rc == AURA_OK);
      if (st.state != AURA_RUN_RUNNING) return st.state;
    }
    return st.state;
  }
};

json sweep(const std::string& move, const json& parameters = json::object()) {
  return {{"skill", "sweep"},
          {"parameters", parameters},
          {"skill_definition", {{"id", "sweep"}, {"executor", "prog"}, {"x-inline-program", {"set_speed(0.5)", move}}}}};
}

act::Joints joints_of(const std::string& name) {
  json named;
  std::ifstream(kTask / "named_positions.json") >> named;
  act::Joints q;
  for (int i = 0; i < 6; ++i) q[i] = named["positions"][name]["joints"][static_cast<std::size_t>(i)].get<double>();
  return q;
}

// The panel at the fixture's "path" place, in a checker of the test's own (finer resolution).
act::CollisionChecker panel_checker() {
  act::CollisionScene scene;
  act::SceneBox panel;
  panel.name = "panel";
  panel.pose.translation() = Eigen::Vector3d(-0.61, -0.11, 0.3);
  panel.size = Eigen::Vector3d(0.1, 0.03, 0.6);
  scene.boxes.push_back(panel);
  scene.planes.push_back(act::ScenePlane{"bench", Eigen::Vector3d::UnitZ(), -0.05});
  act::CollisionOptions fine;
  fine.resolution = 0.005;
  return act::CollisionChecker(scene, fine);
}

}  // namespace

TEST_CASE("live scene: a panel the person put on the path refuses the skill before the robot moves") {
  TestHost host;
  Plugin plugin(host);
  const act::Joints left = joints_of("left_of_shelf"), right = joints_of("right_of_shelf");
  REQUIRE(panel_checker().check_segment(left, right).collides);  // the fixture's premise
  std::uint64_t run = 0;

  host.panel_at = "path";
  REQUIRE(plugin.start(sweep("movej(right_of_shelf)"), run) == AURA_INVALID_ARGUMENT);
  const std::string error = plugin.error();
  INFO(error);
  CHECK_THAT(error, Catch::Contains("the motion check refuses the program before the robot moves"));
  CHECK_THAT(error, Catch::Contains("live objects: panel (box"));
  CHECK_THAT(error, Catch::Contains("collides with panel (clearance -"));
  CHECK_THAT(error, Catch::Contains("segment 1 (movej(right_of_shelf))"));
  host.now += 500 * kMs;
  std::uint64_t none = 0;
  (void)plugin.start(sweep("movej(left_of_shelf)"), none);  // a no-op run only to step the twin
  (void)plugin.run_to_end(host, none);
  REQUIRE(host.last_joints());
  CHECK((*host.last_joints() - left).cwiseAbs().maxCoeff() < 1e-9);  // it never moved

  SECTION("the same program passes with the panel elsewhere, or held by the person") {
    for (const std::string at : {"aside", "human"}) {
      host.panel_at = at;
      REQUIRE(plugin.start(sweep("movej(right_of_shelf)"), run) == AURA_OK);
      CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
      CHECK((*host.last_joints() - right).cwiseAbs().maxCoeff() < 1e-3);
      REQUIRE(plugin.start(sweep("movej(left_of_shelf)"), run) == AURA_OK);  // and back
      CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
    }
  }
  SECTION("a skill acting on the panel does not avoid it") {
    REQUIRE(plugin.start(sweep("movej(right_of_shelf)", {{"item", "panel"}}), run) == AURA_OK);
    CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
  }
}

TEST_CASE("live scene: with plan=true the planner routes round the moved panel, and the event carries the path") {
  TestHost host;
  Plugin plugin(host);
  const act::Joints left = joints_of("left_of_shelf"), right = joints_of("right_of_shelf");
  std::uint64_t run = 0;
  host.panel_at = "path";
  REQUIRE(plugin.start(sweep("movej(right_of_shelf, plan=true)"), run) == AURA_OK);
  CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
  CHECK((*host.last_joints() - right).cwiseAbs().maxCoeff() < 1e-3);
  const auto planned = host.events("motion_planned");
  REQUIRE(planned.size() == 1);
  const json& e = planned[0];
  CHECK(e["run"] == run);
  CHECK(e["skill"] == "sweep");
  CHECK_THAT(e["scene"].get<std::string>(), Catch::Contains("panel"));
  std::vector<act::Joints> path;
  for (const auto& w : e["waypoints"]) {
    act::Joints q;
    for (int i = 0; i < 6; ++i) q[i] = w[static_cast<std::size_t>(i)].get<double>();
    path.push_back(q);
  }
  REQUIRE(path.size() >= 3);
  CHECK((path.front() - left).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((path.back() - right).cwiseAbs().maxCoeff() < 1e-9);
  REQUIRE(e["tcp_m"].size() == path.size());
  CHECK(e["length_rad"].get<double>() > (right - left).norm());
  CHECK(e["planning_time_s"].get<double>() > 0.0);
  const act::SegmentReport along = panel_checker().check_path(path);
  INFO(along.closest.body_a << " vs " << along.closest.body_b << " at " << along.closest.clearance);
  CHECK_FALSE(along.collides);

  // With the panel aside the straight move is clear: nothing is planned.
  host.panel_at = "aside";
  REQUIRE(plugin.start(sweep("movej(left_of_shelf, plan=true)"), run) == AURA_OK);
  CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
  CHECK(host.events("motion_planned").size() == 1);
}
