// Teleoperation through the prog executor's C ABI (prog_harness.hpp): a run with "teleop":
// true, steered by maintain teleop_input.
//  - The twin on the test's clock: the flange follows a +x twist; a released deadman stops
//    the arm in that call (the next control period's joints are the same); an input stream
//    that stops stops the arm once input_timeout_s has passed, not before; nothing else starts
//    while teleoperated; teleop_end ends the run succeeded, cancel ends it cancelled.
//  - The UR backend against the local fake controller: the velocity stream arrives as speedj
//    programs inside the heartbeat watch, the fake arm moves, and a released deadman sends
//    the stop.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "aura/action/kinematics.hpp"
#include "fake_ur_controller.hpp"
#include "ur_fixture.hpp"
#include "prog_harness.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
using namespace prog_test;

namespace {

const fs::path kFixtures = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/programs";
const json kTeleop = {{"skill", "operator:teleop"}, {"parameters", json::object()}, {"teleop", true}};

std::string fixture_task() {
  return task_json("fixture", kFixtures, {{"skills", {{{"id", "nothing"}, {"executor", "prog"}}}}});
}

json input(std::uint64_t run, double vx, double vz, bool deadman) {
  return {{"action", "teleop_input"}, {"run", run}, {"twist", {vx, 0.0, vz, 0.0, 0.0, 0.0}}, {"deadman", deadman}};
}

Eigen::Vector3d flange(const aura::action::Joints& q) { return aura::action::ur5::forward(q).translation(); }

}  // namespace

TEST_CASE("teleoperation on the twin: the flange follows the twist, a released deadman stops it in that call") {
  Host host(fixture_task());
  Instance in(host, R"({"evidence_rate_hz": 125})");
  std::uint64_t run = 0;
  REQUIRE(in.start(kTeleop, run) == AURA_OK);
  CHECK(in.status(run).state == AURA_RUN_RUNNING);
  const Eigen::Vector3d start = flange(*host.last_joints());
  aura_status rc = AURA_OK;
  for (int i = 0; i < 100; ++i) {  // 1 s at 100 Hz of host time
    (void)in.maintain(input(run, 0.05, 0.0, true), rc);
    REQUIRE(rc == AURA_OK);
    host.now += 10 * kMs;
    (void)in.status(run);
  }
  const Eigen::Vector3d moved = flange(*host.last_joints());
  CHECK(moved.x() - start.x() > 0.035);  // 0.05 m/s for 1 s less the acceleration ramp and DLS's damping
  CHECK(moved.x() - start.x() < 0.055);
  CHECK(std::abs(moved.y() - start.y()) < 0.003);
  CHECK(std::abs(moved.z() - start.z()) < 0.003);

  // Nothing else starts while teleoperated.
  std::uint64_t other = 0;
  CHECK(in.start(json{{"skill", "nothing"}, {"skill_definition", {{"id", "nothing"}, {"x-inline-program", {"wait(0.1)"}}}}},
                 other) == AURA_BUSY);
  CHECK_THAT(in.error(), Catch::Contains("teleoperation"));

  const json answer = json::parse(in.maintain(input(run, 0.05, 0.0, false), rc));
  REQUIRE(rc == AURA_OK);
  CHECK_FALSE(answer["moving"].get<bool>());
  const auto released_at = *host.last_joints();
  host.now += 8 * kMs;  // one control period
  (void)in.status(run);
  const auto after_one_period = *host.last_joints();
  host.now += 200 * kMs;
  (void)in.status(run);
  CHECK((after_one_period - released_at).norm() < 1e-3);  // at most the period the release came in
  CHECK((*host.last_joints() - after_one_period).norm() < 1e-12);
  const auto stops = host.events("teleop_stop");
  REQUIRE(!stops.empty());
  CHECK(stops.back()["reason"] == "deadman released");

  (void)in.maintain({{"action", "teleop_end"}, {"run", run}}, rc);
  REQUIRE(rc == AURA_OK);
  CHECK(in.status(run).state == AURA_RUN_SUCCEEDED);
  (void)in.maintain(input(run, 0.05, 0.0, true), rc);
  CHECK(rc == AURA_BUSY);  // no teleoperation run any more
}

TEST_CASE("teleoperation on the twin: a stream that stops stops the arm after input_timeout_s, not before") {
  Host host(fixture_task());
  Instance in(host, R"({"evidence_rate_hz": 125, "teleop": {"input_timeout_s": 0.1}})");
  std::uint64_t run = 0;
  REQUIRE(in.start(kTeleop, run) == AURA_OK);
  aura_status rc = AURA_OK;
  for (int i = 0; i < 30; ++i) {
    (void)in.maintain(input(run, 0.0, 0.04, true), rc);
    host.now += 10 * kMs;
    (void)in.status(run);
  }
  host.now += 80 * kMs;  // 90 ms since the last input: still moving
  (void)in.status(run);
  CHECK(host.events("teleop_stop").empty());
  host.now += 30 * kMs;  // 120 ms
  (void)in.status(run);
  const auto stops = host.events("teleop_stop");
  REQUIRE(stops.size() == 1);
  CHECK_THAT(stops[0]["reason"].get<std::string>(), Catch::StartsWith("input lost"));
  CHECK(in.status(run).state == AURA_RUN_RUNNING);  // the run goes on

  REQUIRE(in.x().cancel(in.self, run) == AURA_OK);
  const aura_run_status st = in.status(run);
  CHECK(st.state == AURA_RUN_CANCELLED);
}

TEST_CASE("teleoperation on the twin: a malformed input is refused with the field") {
  Host host(fixture_task());
  Instance in(host, "{}");
  std::uint64_t run = 0;
  REQUIRE(in.start(kTeleop, run) == AURA_OK);
  aura_status rc = AURA_OK;
  (void)in.maintain({{"action", "teleop_input"}, {"run", run}, {"twist", {1, 2}}, {"deadman", true}}, rc);
  CHECK(rc == AURA_INVALID_ARGUMENT);
  CHECK_THAT(in.error(), Catch::Contains("/twist"));
  (void)in.maintain({{"action", "teleop_input"}, {"run", run}, {"twist", {0, 0, 0, 0, 0, 0}}}, rc);
  CHECK(rc == AURA_INVALID_ARGUMENT);
  CHECK_THAT(in.error(), Catch::Contains("/deadman"));
}

TEST_CASE("teleoperation on a UR controller: the velocity stream arrives as speedj, the release as a stop") {
  aura::test::FakeUrOptions fo;
  aura::test::FakeUrController fake(fo);
  Host host(fixture_task());
  host.wall_clock = true;
  Instance in(host, json{{"live_thread", true}, {"evidence_rate_hz", 50}, {"backend", ur_backend(fake, {{"rtde_frequency", 125}})}}.dump());
  std::uint64_t run = 0;
  for (int i = 0; i < 400 && in.start(kTeleop, run) != AURA_OK; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(run != 0);
  const aura::action::Joints before = fake.joints();
  aura_status rc = AURA_OK;
  for (int i = 0; i < 50; ++i) {  // 0.5 s at 100 Hz
    (void)in.maintain(input(run, 0.05, 0.0, true), rc);
    REQUIRE(rc == AURA_OK);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::size_t speedj = 0;
  bool watched = true;
  for (const auto& s : fake.scripts()) {
    if (s.find("speedj(") == std::string::npos) continue;
    ++speedj;
    watched = watched && s.find("read_input_integer_register(") != std::string::npos;  // the heartbeat watch
  }
  CHECK(speedj >= 10);
  CHECK(watched);
  CHECK((fake.joints() - before).norm() > 0.005);
  (void)in.maintain(input(run, 0.05, 0.0, false), rc);
  REQUIRE(rc == AURA_OK);
  const aura::action::Joints released = fake.joints();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK_FALSE(fake.moving());
  CHECK((fake.joints() - released).norm() < 0.02);  // braked at stop_deceleration, no further stream
  REQUIRE(in.x().cancel(in.self, run) == AURA_OK);
}
