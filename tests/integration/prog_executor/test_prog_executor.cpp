// Loads build/lib/aura/plugins/aura_prog.so with dlopen and drives it through the C ABI
// with a small host table whose clock the test controls (prog_harness.hpp).
#include <catch2/catch.hpp>

#include <aura/plugin.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "fake_ur_controller.hpp"
#include "ur_fixture.hpp"
#include "prog_harness.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
using namespace prog_test;

namespace {

const fs::path kFixtures = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/programs";

// The test's host: the fixture programs' task with three skills of its own.
struct TestHost : Host {
  explicit TestHost(const fs::path& dir = kFixtures)
      : Host(task_json("fixture", dir,
                       {{"skills",
                         {{{"id", "wait_a_bit"}, {"executor", "prog"}, {"x-inline-program", {"wait({seconds})"}},
                           {"parameters", {{"seconds", 0.5}}}},
                          {{"id", "nothing"}, {"executor", "prog"}},
                          {{"id", "brief_wait"}, {"instance_of", "wait_a_bit"}, {"parameters", {{"seconds", 0.2}}}}}}})) {}
};

json pick_invocation() {
  return {{"skill", "pick"},
          {"parameters", {{"source", "storage_pick"}, {"destination", "workplace_drop"}, {"lift", 0.08}}},
          {"program", (kFixtures / "pick_and_place.prog").string()},
          {"skill_definition", {{"id", "pick"}, {"executor", "prog"}, {"program", "pick_and_place.prog"}}}};
}

// Polls status every `step` of host time until the run ends.
aura_run_status run_to_end(TestHost& host, Instance& in, std::uint64_t run, std::int64_t step = 100 * kMs) {
  aura_run_status st = in.status(run);
  double progress = st.progress;
  for (int i = 0; i < 2000 && st.state == AURA_RUN_RUNNING; ++i) {
    host.now += step;
    st = in.status(run);
    REQUIRE(st.progress >= progress);
    progress = st.progress;
  }
  return st;
}

}  // namespace

TEST_CASE("the plugin describes itself as the prog skill executor") {
  const aura_plugin_descriptor* d = &prog_plugin();
  CHECK(d->kind == AURA_KIND_SKILL_EXECUTOR);
  CHECK(std::string(d->name) == "prog");
  CHECK(json::parse(d->config_schema)["properties"].contains("speed_scale"));
  TestHost host;
  Instance in(host, "{}");
  const json served = json::parse(view(in.x().served(in.self)));
  CHECK(served["executors"] == json::array({"prog"}));
  CHECK(served["skills"] == "*");
}

TEST_CASE("a bad config is refused with the field named") {
  TestHost host;
  aura_instance* self = nullptr;
  const aura_plugin_descriptor* d = &prog_plugin();
  const std::string config = R"({"speed_scale": 2.0, "colour": "red"})";
  CHECK(d->create(&host.api, host.ctx(), view(config), &self) != AURA_OK);
  CHECK(self == nullptr);
  const std::string why = view(d->last_error(nullptr));
  CHECK_THAT(why, Catch::Contains("/speed_scale"));
  CHECK_THAT(why, Catch::Contains("colour"));
  const std::string bad_start = R"({"initial_position": "nowhere"})";
  CHECK(d->create(&host.api, host.ctx(), view(bad_start), &self) == AURA_INVALID_ARGUMENT);
  CHECK_THAT(view(d->last_error(nullptr)), Catch::Contains("nowhere"));
}

TEST_CASE("a skill runs its program to success, with evidence and run_finished") {
  TestHost host;
  Instance in(host, R"({"evidence_rate_hz": 2, "initial_position": "home"})");
  std::uint64_t run = 0;
  REQUIRE(in.start(pick_invocation(), run) == AURA_OK);
  CHECK(run != 0);
  aura_run_status st = in.status(run);
  CHECK(st.state == AURA_RUN_RUNNING);
  CHECK_THAT(view(st.message), Catch::StartsWith("pick_and_place:"));
  // A second run while this one is going is refused as busy.
  std::uint64_t other = 0;
  CHECK(in.start(pick_invocation(), other) == AURA_BUSY);
  st = run_to_end(host, in, run);
  CHECK(st.state == AURA_RUN_SUCCEEDED);
  CHECK(st.progress == 1.0);
  REQUIRE(host.finished.size() == 1);
  CHECK(host.finished[0] == std::make_pair(run, AURA_RUN_SUCCEEDED));
  // Evidence: the robot's state at a modest rate, naming the running instruction.
  REQUIRE(host.evidence.size() > 5);
  bool saw_instruction = false;
  for (const json& e : host.evidence) {
    const json& robot = e["extensions"]["robot"];
    REQUIRE(robot["joints"].size() == 6);
    saw_instruction |= robot.value("instruction", json()).is_string();
  }
  CHECK(saw_instruction);
  CHECK(host.evidence.back()["extensions"]["robot"]["program_state"] == "succeeded");
  // Finished runs stay queryable; a new run may start.
  CHECK(in.status(run).state == AURA_RUN_SUCCEEDED);
  REQUIRE(in.start(pick_invocation(), other) == AURA_OK);
  CHECK(other == run + 1);
}

TEST_CASE("a program with errors is refused whole with file:line:column") {
  TestHost host;
  Instance in(host, "{}");
  json inv = pick_invocation();
  inv["parameters"].erase("lift");
  std::uint64_t run = 0;
  CHECK(in.start(inv, run) == AURA_INVALID_ARGUMENT);
  CHECK_THAT(in.error(), Catch::Contains("pick_and_place.prog:8:") && Catch::Contains("missing parameter 'lift'"));
  CHECK(host.finished.empty());
  CHECK(in.start(json{{"skill", "nothing"}, {"program", nullptr}}, run) == AURA_INVALID_ARGUMENT);
  CHECK_THAT(in.error(), Catch::Contains("has no program"));
  const std::string garbage = "not json";
  CHECK(in.x().start(in.self, view(garbage), &run) == AURA_INVALID_ARGUMENT);
  aura_status rc = AURA_OK;
  in.status(12345, &rc);
  CHECK(rc == AURA_NOT_FOUND);
}

TEST_CASE("the motion check refuses a program through the shelf before the robot moves") {
  const fs::path dir = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/tasks/shelf_in_the_way";
  TestHost host(dir);
  Instance in(host, R"({"evidence_rate_hz": 0, "initial_position": "left_of_shelf"})");
  auto invocation = [&](const std::string& skill) {
    return json{{"skill", skill},
                {"program", (dir / "programs" / (skill + ".prog")).string()},
                {"skill_definition", {{"id", skill}, {"executor", "prog"}, {"program", "programs/" + skill + ".prog"}}}};
  };
  std::uint64_t run = 0;
  CHECK(in.start(invocation("sweep_through"), run) == AURA_INVALID_ARGUMENT);
  CHECK_THAT(in.error(), Catch::Contains("the motion check refuses the program before the robot moves") &&
                             Catch::Contains("sweep_through.prog:4:1: program sweep_through, segment 2 (movej(right_of_shelf)): "
                                             "wrist_2 collides with shelf (clearance -0.00"));
  CHECK(host.finished.empty());
  // Over the board: checked from the arm's live joints, then run to success.
  REQUIRE(in.start(invocation("go_around"), run) == AURA_OK);
  CHECK(run_to_end(host, in, run).state == AURA_RUN_SUCCEEDED);
  // Now at right_of_shelf: a one-line program back to the left is refused too -- its only
  // motion is checked from the arm's live joints, which --check cannot know.
  CHECK(in.start(json{{"skill", "back"}, {"program", nullptr},
                      {"skill_definition", {{"id", "back"}, {"executor", "prog"}, {"x-inline-program", {"movej(left_of_shelf)"}}}}},
                 run) == AURA_INVALID_ARGUMENT);
  CHECK_THAT(in.error(), Catch::Contains("segment 1 (movej(left_of_shelf)): tool collides with shelf"));
}

TEST_CASE("a skill without a program file runs its x-inline-program") {
  TestHost host;
  Instance in(host, R"({"evidence_rate_hz": 0})");
  std::uint64_t run = 0;
  // The definition comes from read_task's skills when the invocation has none.
  REQUIRE(in.start(json{{"skill", "wait_a_bit"}, {"parameters", {{"seconds", 1.5}}}, {"program", nullptr}}, run) == AURA_OK);
  host.now += 1400 * kMs;
  CHECK(in.status(run).state == AURA_RUN_RUNNING);
  host.now += 200 * kMs;
  CHECK(in.status(run).state == AURA_RUN_SUCCEEDED);
  CHECK(host.evidence.empty());
}

TEST_CASE("an instance_of skill runs its base skill's program with its own parameters") {
  TestHost host;
  Instance in(host, R"({"evidence_rate_hz": 0})");
  std::uint64_t run = 0;
  REQUIRE(in.start(json{{"skill", "brief_wait"}, {"program", nullptr},
                        {"skill_definition", {{"id", "brief_wait"}, {"instance_of", "wait_a_bit"}, {"parameters", {{"seconds", 0.2}}}}}},
                   run) == AURA_OK);
  host.now += 150 * kMs;
  CHECK(in.status(run).state == AURA_RUN_RUNNING);
  host.now += 100 * kMs;
  CHECK(in.status(run).state == AURA_RUN_SUCCEEDED);
}

TEST_CASE("cancel stops a run mid-motion and reports it cancelled") {
  TestHost host;
  fs::remove(fs::temp_directory_path() / "aura_prog_events.jsonl");
  Instance in(host, R"({"event_log": ")" + (fs::temp_directory_path() / "aura_prog_events.jsonl").string() + R"("})");
  std::uint64_t run = 0;
  REQUIRE(in.start(pick_invocation(), run) == AURA_OK);
  host.now += 1500 * kMs;
  REQUIRE(in.status(run).state == AURA_RUN_RUNNING);
  REQUIRE(in.x().cancel(in.self, run) == AURA_OK);
  CHECK(in.status(run).state == AURA_RUN_CANCELLED);
  REQUIRE(host.finished.size() == 1);
  CHECK(host.finished[0].second == AURA_RUN_CANCELLED);
  CHECK(in.x().cancel(in.self, run) == AURA_OK);  // safe on a finished run
  CHECK(in.x().cancel(in.self, 999) == AURA_NOT_FOUND);
  // The event log has one JSON line per instruction that ran.
  std::ifstream log(fs::temp_directory_path() / "aura_prog_events.jsonl");
  std::string line;
  std::vector<json> events;
  while (std::getline(log, line)) events.push_back(json::parse(line));
  REQUIRE(events.size() >= 2);
  CHECK(events.front()["instruction"] == "set_speed(0.5)");
  CHECK(events.back()["result"] == "stopped");
  CHECK(events.back()["end"].get<double>() >= events.back()["start"].get<double>());
  fs::remove(fs::temp_directory_path() / "aura_prog_events.jsonl");
}

TEST_CASE("offline runs are reproducible bit for bit") {
  auto record = [] {
    TestHost host;
    Instance in(host, R"({"evidence_rate_hz": 10})");
    std::uint64_t run = 0;
    REQUIRE(in.start(pick_invocation(), run) == AURA_OK);
    run_to_end(host, in, run, 33 * kMs);
    std::string all;
    for (const json& e : host.evidence) all += e.dump() + "\n";
    return all;
  };
  const std::string a = record(), b = record();
  CHECK(a.size() > 1000);
  CHECK(a == b);
}

TEST_CASE("live mode steps the twin on its own thread and stops it in destroy") {
  TestHost host;
  host.wall_clock = true;
  {
    Instance in(host, R"({"live_thread": true, "evidence_rate_hz": 20})");
    std::uint64_t run = 0;
    REQUIRE(in.start(json{{"skill", "wait_a_bit"}, {"parameters", {{"seconds", 0.3}}}}, run) == AURA_OK);
    for (int i = 0; i < 200; ++i) {
      {
        std::lock_guard l(host.mutex);
        if (!host.finished.empty()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::lock_guard l(host.mutex);
    REQUIRE(host.finished.size() == 1);
    CHECK(host.finished[0].second == AURA_RUN_SUCCEEDED);
  }
  // After destroy nothing calls the host any more.
  std::size_t evidence;
  {
    std::lock_guard l(host.mutex);
    evidence = host.evidence.size();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::lock_guard l(host.mutex);
  CHECK(host.evidence.size() == evidence);
}

// ---------------------------------------------------------------- the UR controller backend

namespace {

std::string ur_config(const aura::test::FakeUrController& fake) {
  return json{{"live_thread", true}, {"evidence_rate_hz", 20}, {"backend", ur_backend(fake)}}.dump();
}

json ur_invocation() {
  return {{"skill", "on_the_arm"},
          {"skill_definition",
           {{"id", "on_the_arm"},
            {"executor", "prog"},
            {"x-inline-program", {"movej(above_table)", "closegripper", "movej(home)", "opengripper"}}}}};
}

template <class Pred>
bool eventually(TestHost& host, Pred pred, int ms = 5000) {
  for (int i = 0; i < ms / 5; ++i) {
    {
      std::lock_guard l(host.mutex);
      if (pred()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::lock_guard l(host.mutex);
  return pred();
}

bool has_status(const std::vector<json>& evidence, const std::string& status) {
  for (const auto& e : evidence)
    if (e.contains("robot") && e["robot"].value("status", "") == status) return true;
  return false;
}

}  // namespace

TEST_CASE("backend ur: a bad robot block is refused with the field named") {
  TestHost host;
  aura_instance* self = nullptr;
  const aura_plugin_descriptor* d = &prog_plugin();
  for (const auto& [config, named] :
       std::vector<std::pair<std::string, std::string>>{{R"({"backend": "ros"})", "/backend"},
                                                        {R"({"backend": {"ur": {"rtde_port": 30004}}})", "/backend/ur: missing required field \"host\""},
                                                        {R"({"backend": {"ur": {"host": "r", "rtde_port": 70000}}})", "/backend/ur/rtde_port: found integer 70000, expected at most 65535"},
                                                        {R"({"backend": {"ur": {"host": "r", "heartbeat_register": 48}}})", "/backend/ur/heartbeat_register: found integer 48, expected at most 47"},
                                                        {R"({"backend": {"ur": {"host": "r", "heartbeat_timeout_s": 3}}})", "/backend/ur/heartbeat_timeout_s: found integer 3, expected at most 2"},
                                                        {R"({"backend": {"ur": {"host": "r", "heartbeat_timeout_s": 0.02}}})",
                                                         "/backend/ur/heartbeat_timeout_s: found number 0.02, expected at least 5 control periods (0.04 s at rtde_frequency 125.0 Hz)"},
                                                        {R"({"backend": {"ur": {"host": "r"}}, "initial_joints": [0,0,0,0,0,0]})",
                                                         "/initial_joints: applies to the \"sim\" backend only"}}) {
    INFO(config);
    CHECK(d->create(&host.api, host.ctx(), view(config), &self) == AURA_INVALID_ARGUMENT);
    CHECK(self == nullptr);
    CHECK_THAT(view(d->last_error(nullptr)), Catch::Contains(named));
  }
}

TEST_CASE("backend ur: a skill runs on the controller through the plugin") {
  aura::test::FakeUrOptions fo;
  fo.time_scale = 20;
  aura::test::FakeUrController fake(fo);
  TestHost host;
  host.wall_clock = true;
  Instance in(host, ur_config(fake));
  REQUIRE(eventually(host, [&] { return has_status(host.evidence, "idle"); }));  // connected
  std::uint64_t run = 0;
  REQUIRE(in.start(ur_invocation(), run) == AURA_OK);
  REQUIRE(eventually(host, [&] { return !host.finished.empty(); }));
  {
    std::lock_guard l(host.mutex);
    INFO(host.finished_messages[0]);
    CHECK(host.finished[0] == std::make_pair(run, AURA_RUN_SUCCEEDED));
  }
  std::size_t moves = 0;
  for (const auto& s : fake.scripts()) moves += s.find("movej(") != std::string::npos;
  CHECK(moves == 2);
  CHECK(fake.gripper_position() == 0);
  bool closed = false;
  for (const auto& c : fake.gripper_commands()) closed |= c.rfind("SET POS 255 ", 0) == 0;
  CHECK(closed);
}

TEST_CASE("backend ur: while the controller is unreachable the robot is unavailable and nothing starts") {
  aura::test::FakeUrOptions fo;
  fo.time_scale = 20;
  aura::test::FakeUrController fake(fo);
  TestHost host;
  host.wall_clock = true;
  Instance in(host, ur_config(fake));
  REQUIRE(eventually(host, [&] { return has_status(host.evidence, "idle"); }));
  {
    std::lock_guard l(host.mutex);
    CHECK(has_status(host.evidence, "unavailable"));  // until it had connected
    host.evidence.clear();
  }
  fake.drop_connections(/*refuse=*/true);
  REQUIRE(eventually(host, [&] { return has_status(host.evidence, "unavailable"); }));
  std::uint64_t run = 0;
  CHECK(in.start(ur_invocation(), run) == AURA_BUSY);
  CHECK_THAT(in.error(), Catch::Contains("the robot is unavailable"));
  {
    std::lock_guard l(host.mutex);
    bool event = false;
    for (const auto& e : host.evidence)
      if (e.contains("events")) event |= e["events"][0]["type"] == "robot_connection_lost";
    CHECK(event);
    host.evidence.clear();
  }
  fake.accept_connections();
  REQUIRE(eventually(host, [&] { return has_status(host.evidence, "idle"); }));
  REQUIRE(in.start(ur_invocation(), run) == AURA_OK);
  REQUIRE(eventually(host, [&] { return !host.finished.empty(); }));
  std::lock_guard l(host.mutex);
  CHECK(host.finished.back().second == AURA_RUN_SUCCEEDED);
}

namespace {

// Calls the plugin's maintain (ABI 1.3) with {"action": action}; the answer or last_error.
aura_status maintain(Instance& in, const std::string& action, json& answer) {
  const std::string request = json{{"action", action}}.dump();
  std::string text;
  const aura_status s = in.x().maintain(
      in.self, view(request), [](void* user, aura_string_view v) { *static_cast<std::string*>(user) = view(v); }, &text);
  answer = s == AURA_OK ? json::parse(text) : json(in.error());
  return s;
}

}  // namespace

TEST_CASE("maintain: the twin has nothing to clear; an unknown action is not supported") {
  TestHost host;
  Instance in(host, "{}");
  REQUIRE(prog_plugin().abi_minor == 3);  // it offers maintain
  REQUIRE(AURA_HAS_FIELD(&in.x(), aura_skill_executor_api, maintain));
  json answer;
  REQUIRE(maintain(in, "clear_protective_stop", answer) == AURA_OK);
  CHECK(answer["cleared"] == false);
  CHECK(answer["backend"] == "sim");
  CHECK(answer["message"] == "nothing to clear: the simulated twin has no protective or emergency stop");
  CHECK(maintain(in, "reboot", answer) == AURA_NOT_SUPPORTED);
  CHECK(answer == "prog: maintain: unknown action 'reboot' (this executor knows clear_protective_stop, robot_state, teach, teleop_input and teleop_end)");
}

TEST_CASE("backend ur: a protective stop mid-run is cleared through maintain once the controller allows it") {
  aura::test::FakeUrOptions fo;
  fo.unlock_delay_s = 0.3;
  aura::test::FakeUrController fake(fo);
  TestHost host;
  host.wall_clock = true;
  Instance in(host, ur_config(fake));
  REQUIRE(eventually(host, [&] { return has_status(host.evidence, "idle"); }));
  std::uint64_t run = 0;
  REQUIRE(in.start(ur_invocation(), run) == AURA_OK);
  REQUIRE(eventually(host, [&] { return fake.moving(); }));
  fake.protective_stop();
  REQUIRE(eventually(host, [&] { return !host.finished.empty(); }));
  {
    std::lock_guard l(host.mutex);
    CHECK(host.finished[0] == std::make_pair(run, AURA_RUN_FAILED));
    CHECK_THAT(host.finished_messages[0], Catch::Contains("PROTECTIVE_STOP"));
  }
  json answer;
  REQUIRE(maintain(in, "robot_state", answer) == AURA_OK);
  CHECK(answer["safety_mode"] == "PROTECTIVE_STOP");
  CHECK(answer["interrupted_run"] == run);
  // Nothing starts during the stop; the unlock within the controller's wait is refused.
  std::uint64_t refused_run = 0;
  CHECK(in.start(ur_invocation(), refused_run) == AURA_BUSY);
  CHECK_THAT(in.error(), Catch::Contains("the controller is in safety mode PROTECTIVE_STOP"));
  CHECK(maintain(in, "clear_protective_stop", answer) == AURA_BUSY);
  CHECK_THAT(answer.get<std::string>(), Catch::StartsWith("prog: the controller refused to unlock the protective stop: "
                                                          "Cannot unlock protective stop until 5s after occurrence"));
  // The fake counts the stop's age in its own simulated ticks, which lag wall time on a
  // loaded machine: ask again until the controller allows it (each refusal is the same).
  int cleared = AURA_BUSY;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((cleared = maintain(in, "clear_protective_stop", answer)) == AURA_BUSY &&
         std::chrono::steady_clock::now() < deadline) {
    CHECK_THAT(answer.get<std::string>(), Catch::Contains("Cannot unlock protective stop"));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  INFO(answer.dump());
  REQUIRE(cleared == AURA_OK);
  CHECK(answer["cleared"] == true);
  CHECK(answer["interrupted_run"] == run);
  CHECK(answer["robot_mode"] == "RUNNING");
  CHECK(answer["message"] == "cleared: the controller reports safety mode NORMAL and robot mode RUNNING");
  REQUIRE(eventually(host, [&] {
    for (const auto& e : host.evidence)
      if (e.contains("events") && e["events"][0]["type"] == "robot_safety_cleared") return true;
    return false;
  }));
  {
    std::lock_guard l(host.mutex);
    bool stop_event = false;
    for (const auto& e : host.evidence)
      if (e.contains("events") && e["events"][0]["type"] == "robot_safety") stop_event = e["events"][0]["run"] == run;
    CHECK(stop_event);
  }
  REQUIRE(in.start(ur_invocation(), run) == AURA_OK);
  REQUIRE(eventually(host, [&] { return host.finished.size() == 2; }));
  std::lock_guard l(host.mutex);
  CHECK(host.finished[1] == std::make_pair(run, AURA_RUN_SUCCEEDED));
}
