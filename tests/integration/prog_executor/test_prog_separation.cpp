// Speed and separation monitoring in the prog executor, loaded as a shared object through the
// real C ABI: the test's host serves a world whose extensions.human_keypoints it moves, and
// checks what the executor does to the arm and which events it emits. The UR cases run
// against the local fake controller: the speed fraction arrives in the RTDE speed slider
// inputs, the stop as stopj (a pause) or stopj plus the dashboard's `stop`.
#include <catch2/catch.hpp>

#include <aura/plugin.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "aura/action/separation.hpp"
#include "fake_ur_controller.hpp"
#include "ur_fixture.hpp"
#include "prog_harness.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
namespace act = aura::action;
using namespace prog_test;

namespace {

const fs::path kFixtures = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/programs";

// The host serves a world with one keypoint of the person, seen "now" at every read.
struct TestHost : Host {
  std::optional<Eigen::Vector3d> person;

  TestHost() : Host(task_json("fixture", kFixtures, json::object())) {
    world = [this] { return world_now(); };
  }
  void person_at(const Eigen::Vector3d& p) {
    std::lock_guard l(mutex);
    person = p;
  }
  // The world as a tracker streaming every cycle would keep it: the keypoint seen now.
  std::string world_now() {
    std::optional<Eigen::Vector3d> p;
    {
      std::lock_guard l(mutex);
      p = person;
    }
    if (!p) return "{}";
    const json k = {{"t", now_s()}, {"frame", "robot_base"}, {"names", {"right_wrist"}}, {"points", {{p->x(), p->y(), p->z()}}}};
    return json{{"extensions", {{"human_keypoints", k}}}}.dump();
  }
  std::vector<json> separation_events() { return events("separation_"); }
};

// Parameters whose distances are easy to reason about: at rest S_p = 1.6 * (0.1 + 0.2) +
// 0.05 + 0.05 = 0.58 m, scaling up to 0.58 + 0.5 = 1.08 m, resume beyond 0.68 m.
json separation(bool auto_resume) {
  return {{"keypoints", "extensions.human_keypoints"},
          {"human_speed_mps", 1.6},
          {"reaction_time_s", 0.1},
          {"stopping_time_s", 0.2},
          {"stopping_distance_m", 0.05},
          {"intrusion_m", 0.0},
          {"human_uncertainty_m", 0.05},
          {"robot_uncertainty_m", 0.0},
          {"warning_margin_m", 0.5},
          {"min_speed_fraction", 0.2},
          {"fraction_step", 0.1},
          {"resume_margin_m", 0.1},
          {"auto_resume", auto_resume},
          {"max_keypoint_age_s", 0.5},
          {"when_unobserved", "stop"},
          {"tool", {{"length_m", 0.16}, {"radius_m", 0.05}}}};
}

json invocation() {
  return {{"skill", "sweep"},
          {"skill_definition",
           {{"id", "sweep"},
            {"executor", "prog"},
            {"x-inline-program", {"set_speed(0.3)", "movej(above_table)", "movej(storage_pick)", "movej(home)"}}}}};
}

// A point `d` m from the arm at q (straight above its highest capsule end).
Eigen::Vector3d point_at_distance(const act::Joints& q, double d) {
  const act::ArmCapsules arm = act::ur5::capsules(q, {0.16, 0.05});
  Eigen::Vector3d top = arm[0].b;
  for (const auto& c : arm)
    for (const Eigen::Vector3d& e : {c.a, c.b})
      if (e.z() > top.z()) top = e;
  double lo = 0.0, hi = 5.0;
  for (int i = 0; i < 60; ++i) {  // the distance grows with the height: bisect
    const double h = 0.5 * (lo + hi);
    const std::array<Eigen::Vector3d, 1> p{top + Eigen::Vector3d(0, 0, h)};
    (act::closest_approach(p, arm)->distance < d ? lo : hi) = h;
  }
  return top + Eigen::Vector3d(0, 0, lo);
}

}  // namespace

TEST_CASE("separation: a bad block is refused naming the field and what was expected") {
  TestHost host;
  const aura_plugin_descriptor* d = &prog_plugin();
  aura_instance* self = nullptr;
  json missing = separation(true);
  missing.erase("reaction_time_s");
  json wrong = separation(true);
  wrong["when_unobserved"] = "guess";
  json hysteresis = separation(true);
  hysteresis["resume_margin_m"] = 0.8;
  for (const auto& [block, expected] :
       std::vector<std::pair<json, std::string>>{{missing, "/separation: missing required field \"reaction_time_s\""},
                                                  {wrong, "/separation/when_unobserved"},
                                                  {hysteresis, "/separation/resume_margin_m: found 0.8, expected at most warning_margin_m (0.5)"}}) {
    const std::string config = json{{"separation", block}}.dump();
    CHECK(d->create(&host.api, host.ctx(), view(config), &self) == AURA_INVALID_ARGUMENT);
    CHECK_THAT(view(d->last_error(nullptr)), Catch::Contains(expected));
  }
}

TEST_CASE("separation on the simulated arm: scaled in the warning band, stopped inside, resumed when the person leaves") {
  TestHost host;
  Instance in(host, json{{"evidence_rate_hz", 125}, {"initial_position", "home"}, {"separation", separation(true)}}.dump());
  host.person_at({3.0, 3.0, 3.0});
  std::uint64_t run = 0;
  REQUIRE(in.start(invocation(), run) == AURA_OK);
  const auto step = [&](int n) {
    for (int i = 0; i < n; ++i) {
      host.now += 40 * kMs;
      CHECK(in.status(run).state == AURA_RUN_RUNNING);
    }
  };
  step(10);
  CHECK(host.separation_events().empty());  // 3 m away: full speed, nothing to report
  // 0.88 m from the arm (0.3 m beyond S_p at rest): scaled, not stopped.
  host.person_at(point_at_distance(*host.last_joints(), 0.88));
  step(1);
  auto events = host.separation_events();
  REQUIRE(!events.empty());
  CHECK(events[0]["type"] == "separation_speed");
  CHECK(events[0]["mode"] == "reduced");
  CHECK(events[0]["fraction"].get<double>() < 1.0);
  CHECK(events[0]["distance_m"].get<double>() < events[0]["warning_distance_m"].get<double>());
  CHECK(events[0]["keypoint"] == "right_wrist");
  CHECK(events[0]["run"] == run);
  // 0.2 m: a protective stop; the program pauses and the arm comes to rest and stays there.
  host.person_at(point_at_distance(*host.last_joints(), 0.2));
  step(1);
  events = host.separation_events();
  CHECK(events.back()["type"] == "separation_stop");
  CHECK(events.back()["fraction"] == 0.0);
  CHECK(events.back()["distance_m"].get<double>() < events.back()["protective_distance_m"].get<double>());
  step(25);  // one second: the braking ends well within it
  const act::Joints held = *host.last_joints();
  step(10);
  CHECK((*host.last_joints() - held).norm() < 1e-9);
  // The person leaves: it resumes by itself and the run ends.
  host.person_at({3.0, 3.0, 3.0});
  aura_run_status st = in.status(run);
  for (int i = 0; i < 1000 && st.state == AURA_RUN_RUNNING; ++i) {
    host.now += 40 * kMs;
    st = in.status(run);
  }
  CHECK(st.state == AURA_RUN_SUCCEEDED);
  events = host.separation_events();
  bool resumed = false;
  for (const auto& e : events) resumed |= e["type"] == "separation_resume" && e["fraction"] == 1.0;
  CHECK(resumed);
}

TEST_CASE("separation without auto_resume: the stop fails the run and holds until an operator clears it") {
  TestHost host;
  Instance in(host, json{{"evidence_rate_hz", 125}, {"initial_position", "home"}, {"separation", separation(false)}}.dump());
  host.person_at({3.0, 3.0, 3.0});
  std::uint64_t run = 0;
  REQUIRE(in.start(invocation(), run) == AURA_OK);
  host.now += 200 * kMs;
  (void)in.status(run);
  host.person_at(point_at_distance(*host.last_joints(), 0.1));
  host.now += 40 * kMs;
  const aura_run_status st = in.status(run);
  CHECK(st.state == AURA_RUN_FAILED);
  CHECK_THAT(view(st.message), Catch::Contains("separation protective stop"));
  std::uint64_t again = 0;
  CHECK(in.start(invocation(), again) == AURA_BUSY);
  aura_status rc = AURA_OK;
  (void)in.maintain({{"action", "clear_protective_stop"}}, rc);
  CHECK(rc == AURA_BUSY);  // the person is still there
  host.person_at({3.0, 3.0, 3.0});
  host.now += 40 * kMs;
  const json answer = json::parse(in.maintain({{"action", "clear_protective_stop"}}, rc));
  REQUIRE(rc == AURA_OK);
  CHECK(answer["cleared"] == true);
  CHECK(in.start(invocation(), again) == AURA_OK);
}

// ---------------------------------------------------------------- the UR controller backend

namespace {

std::string ur_config(const aura::test::FakeUrController& fake, bool auto_resume) {
  return json{{"live_thread", true},
              {"evidence_rate_hz", 50},
              {"separation", separation(auto_resume)},
              {"backend", ur_backend(fake, {{"heartbeat_timeout_s", 1.0}, {"stream_timeout_s", 1.0}})}}
      .dump();
}

template <class Pred>
bool eventually(Pred pred, int ms = 10000) {
  for (int i = 0; i < ms / 5; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

bool connected(TestHost& host) {
  std::lock_guard l(host.mutex);
  for (const auto& e : host.evidence)
    if (e.contains("robot") && e["robot"].value("status", "") == "idle") return true;
  return false;
}

}  // namespace

TEST_CASE("separation on the UR backend: the fraction goes out in the RTDE speed slider, the stop as stopj") {
  aura::test::FakeUrOptions fo;
  fo.time_scale = 0.5;  // a slow arm: the motion is still going when the person comes close
  aura::test::FakeUrController fake(fo);
  TestHost host;
  host.wall_clock = true;
  host.person_at({3.0, 3.0, 3.0});
  Instance in(host, ur_config(fake, true));
  REQUIRE(eventually([&] { return connected(host); }));
  std::uint64_t run = 0;
  REQUIRE(in.start(invocation(), run) == AURA_OK);
  REQUIRE(eventually([&] { return fake.moving(); }));
  // Full speed first: the slider is owned (mask 1) at fraction 1.
  REQUIRE(eventually([&] { return !fake.slider_writes().empty(); }));
  CHECK(fake.slider_writes().front().mask == 1);
  CHECK(fake.slider_writes().front().fraction == 1.0);
  // In the warning band: a fraction below 1 arrives over RTDE.
  host.person_at(point_at_distance(fake.joints(), 0.88));
  REQUIRE(eventually([&] {
    host.person_at(point_at_distance(fake.joints(), 0.88));
    return fake.slider_writes().back().fraction < 1.0;
  }));
  const double fraction = fake.slider_writes().back().fraction;
  CHECK(fraction >= 0.2);
  // Inside the protective distance: the program pauses, its motion stopped by stopj.
  REQUIRE(eventually([&] {
    host.person_at(point_at_distance(fake.joints(), 0.1));
    for (const auto& s : fake.scripts())
      if (s.find("aura_pause") != std::string::npos && s.find("stopj(") != std::string::npos) return true;
    return false;
  }));
  REQUIRE(eventually([&] {
    host.person_at(point_at_distance(fake.joints(), 0.1));
    return !fake.moving();
  }));
  const auto events = host.separation_events();
  bool scaled = false, stopped = false;
  for (const auto& e : events) {
    scaled |= e["type"] == "separation_speed" && e["fraction"].get<double>() < 1.0 && e["distance_m"].is_number();
    stopped |= e["type"] == "separation_stop" && e["distance_m"].is_number();
  }
  CHECK(scaled);
  CHECK(stopped);
  in.x().cancel(in.self, run);
}

TEST_CASE("separation on the UR backend without auto_resume: the stop reaches the dashboard") {
  aura::test::FakeUrOptions fo;
  fo.time_scale = 0.5;
  aura::test::FakeUrController fake(fo);
  TestHost host;
  host.wall_clock = true;
  host.person_at({3.0, 3.0, 3.0});
  Instance in(host, ur_config(fake, false));
  REQUIRE(eventually([&] { return connected(host); }));
  std::uint64_t run = 0;
  REQUIRE(in.start(invocation(), run) == AURA_OK);
  REQUIRE(eventually([&] { return fake.moving(); }));
  REQUIRE(eventually([&] {
    host.person_at(point_at_distance(fake.joints(), 0.1));
    const auto d = fake.dashboard_commands();
    return std::find(d.begin(), d.end(), "stop") != d.end();
  }));
  REQUIRE(eventually([&] {
    std::lock_guard l(host.mutex);
    return !host.finished.empty();
  }));
  std::lock_guard l(host.mutex);
  CHECK(host.finished[0].second == AURA_RUN_FAILED);
  CHECK_THAT(host.finished_messages[0], Catch::Contains("separation protective stop"));
}
