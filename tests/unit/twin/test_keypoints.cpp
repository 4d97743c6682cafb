// The twin's "keypoints" option: the person's 3D keypoints every tick and a reach into the
// arm's path after a robot skill starts (docs/twin.md).
#include <catch2/catch.hpp>

#include <cmath>

#include "aura/json/diagnostic.hpp"
#include "aura/twin/twin.hpp"
#include "twin_fixture.hpp"

using aura::twin::RobotMode;
using aura::twin::Twin;
using aura::twin::TwinOptions;
using nlohmann::json;

namespace {

json with_keypoints(json reach) {
  json s = aura::test::tea_script_json();
  s["keypoints"] = {{"shoulder_z_m", 0.35}, {"hand_z_m", 0.05}, {"reaches", json::array({reach})}};
  return s;
}

json reach() {
  return {{"skill", "bring_water_bottle"}, {"after_s", 1.0}, {"approach_s", 2.0}, {"hold_s", 1.0}, {"hand", 1},
          {"to_m", {-0.42, -0.33, 0.28}}};
}

const json* keypoints_of(const std::vector<json>& events) {
  for (const auto& e : events)
    if (e["type"] == "human_keypoints") return &e;
  return nullptr;
}

std::array<double, 3> point(const json& e, const std::string& name) {
  for (std::size_t i = 0; i < e["names"].size(); ++i)
    if (e["names"][i] == name) return {e["points"][i][0], e["points"][i][1], e["points"][i][2]};
  FAIL("no keypoint " << name);
  return {};
}

}  // namespace

TEST_CASE("the twin emits the person's keypoints in the base frame and reaches after the skill starts") {
  const auto& task = aura::test::tea_preparation();
  TwinOptions o;
  o.robot = RobotMode::follow;
  o.fps = 10.0;
  Twin twin(task, aura::twin::parse_script(with_keypoints(reach()), "twin.json", task), o);
  auto events = twin.advance();
  const json* k = keypoints_of(events);
  REQUIRE(k);
  CHECK((*k)["frame"] == "robot_base");
  CHECK((*k)["names"].size() == 7);
  // The right shoulder is the script's second shoulder (-0.85, -0.22) at 0.35 m; the right
  // wrist the drawn hand at rest (-0.64, -0.24) at 0.05 m; the elbow halfway.
  CHECK(point(*k, "right_shoulder") == std::array<double, 3>{-0.85, -0.22, 0.35});
  const auto rest = point(*k, "right_wrist");
  CHECK(rest[0] == Approx(-0.64));
  CHECK(rest[2] == Approx(0.05));
  CHECK(point(*k, "right_elbow")[2] == Approx(0.2));
  // The twin hears of the host's robot starting the skill at its t = 0: the hand leaves at
  // 1 s, is at the target from 3 s to 4 s and back at rest at 6 s.
  twin.robot_started("bring_water_bottle", json::object(), 0.1);
  std::array<double, 3> at_35{}, at_62{};
  while (twin.t() < 6.25) {
    events = twin.advance();
    const json* e = keypoints_of(events);
    REQUIRE(e);
    if (std::abs(twin.t() - 3.5) < 1e-9) at_35 = point(*e, "right_wrist");
    if (std::abs(twin.t() - 6.2) < 1e-9) at_62 = point(*e, "right_wrist");
    if (std::abs(twin.t() - 3.5) < 1e-9) {
      // The drawn arm follows the reach in x, y.
      CHECK(twin.scene().hands[1][0] == Approx(-0.42));
      CHECK(twin.scene().hands[1][1] == Approx(-0.33));
    }
  }
  CHECK(at_35[0] == Approx(-0.42));
  CHECK(at_35[1] == Approx(-0.33));
  CHECK(at_35[2] == Approx(0.28));
  CHECK(at_62[2] == Approx(0.05));
  CHECK(std::abs(at_62[1] - rest[1]) < 0.02);
}

TEST_CASE("a reach naming an unknown skill, or a bad hand, is refused with its pointer") {
  const auto& task = aura::test::tea_preparation();
  json r = reach();
  r["skill"] = "juggle";
  CHECK_THROWS_WITH(aura::twin::parse_script(with_keypoints(r), "twin.json", task),
                    Catch::Contains("/keypoints/reaches/0/skill") && Catch::Contains("juggle"));
  r = reach();
  r["hand"] = 2;
  CHECK_THROWS_WITH(aura::twin::parse_script(with_keypoints(r), "twin.json", task),
                    Catch::Contains("/keypoints/reaches/0/hand"));
}
