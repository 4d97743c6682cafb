// Teleoperation over the REST API on a real live run (tasks/hand_layup, a generated pattern,
// perception and sound off, the bt-only engine, the prog executor's simulated UR5): the
// controller switch is explicit and gated (busy robot, a latched stop), a twist streamed with
// the deadman held moves the flange along it, a released deadman stops the arm at once, an
// input stream that stops is caught by the executor's own clock, skills and robot moves
// find the robot busy while a teach-in saves the pose, and labeled interventions reach
// summary.json. The task is a copy (the teach-in writes named_positions.json).
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "live_api_run.hpp"
#include "temp_dir.hpp"

namespace http = boost::beast::http;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr const char* kToken = "teleop-token-0123456789abcdef";

// A copy of the task: the teach-in case writes named_positions.json.
struct Fixture {
  aura::test::TempDir scratch;
  aura::test::LiveApiRun run{aura::test::copy_task_dir(AURA_SOURCE_DIR "/tasks/hand_layup", scratch.path()).string(),
                                    {"workflow_config.monitors.perception.enabled=false",
                                     "workflow_config.monitors.sound.enabled=false",
                                     "workflow_config.decision_engine.mode=bt-only",
                                     "workflow_config.skill_executors.prog.config.evidence_rate_hz=50",
                                     "workflow_config.skill_executors.prog.config.joint_velocity=3.1",
                                     "workflow_config.skill_executors.prog.config.joint_acceleration=30",
                                     // below the base's plane too, so the table is what stops a push down
                                     R"(workflow_config.skill_executors.prog.config.teleop={"workspace": {"min": [-0.9, -0.9, -0.6], "max": [0.9, 0.9, 1.0]}})"},
                                    "pattern:64x48@20:600",
                                    kToken};
};

aura::test::LiveApiRun& fixture() {
  static Fixture f;
  return f.run;
}

aura::test::ApiAnswer post(const std::string& target, const json& body) {
  return aura::test::api_request(fixture().server->port(), http::verb::post, target, body.dump(), kToken);
}
json get(const std::string& target) {
  return aura::test::api_request(fixture().server->port(), http::verb::get, target, "", kToken).body_json();
}

template <class Pred>
json wait_for(const std::string& target, Pred pred, std::chrono::seconds limit = 20s) {
  const json last = aura::test::poll_json(fixture().server->port(), target, kToken, pred, limit);
  if (!pred(last)) FAIL("timed out waiting on " << target << "; last answer: " << last.dump());
  return last;
}

json input(double vx, double vy, double vz, bool deadman) {
  return {{"twist", {vx, vy, vz, 0.0, 0.0, 0.0}}, {"deadman", deadman}};
}

// Streams `body` to /api/teleop/input at 50 Hz for `duration`; every answer must be 200.
void stream(const json& body, std::chrono::milliseconds duration) {
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    const auto answer = post("/api/teleop/input", body);
    REQUIRE(answer.status == 200);
    std::this_thread::sleep_for(20ms);
  }
}

std::array<double, 3> tcp(const json& pose) {
  const json& p = pose["tcp"]["position"];
  return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}

void teleop_on() {
  const auto on = post("/api/teleop/start", json::object());
  REQUIRE(on.status == 200);
  wait_for("/api/teleop", [](const json& t) { return t["active"].get<bool>() && t["mode"] == "teleop"; });
}

void teleop_off() {
  REQUIRE(post("/api/teleop/end", json::object()).status == 200);
  wait_for("/api/teleop", [](const json& t) { return !t["active"].get<bool>() && t["mode"] == "program"; });
}

}  // namespace

TEST_CASE("teleoperation is off at first; inputs are refused until it is switched on") {
  const json state = get("/api/teleop");
  CHECK_FALSE(state["active"].get<bool>());
  CHECK(state["mode"] == "program");
  const auto refused = post("/api/teleop/input", input(0.05, 0, 0, true));
  CHECK(refused.status == 409);
  CHECK(refused.code() == "not_teleop");
}

TEST_CASE("malformed teleoperation bodies are refused with the field") {
  CHECK(post("/api/teleop/input", {{"twist", {1, 2, 3}}, {"deadman", true}}).message().find("\"twist\" must be 6 numbers") !=
        std::string::npos);
  CHECK(post("/api/teleop/input", {{"twist", {0, 0, 0, 0, 0, 0}}}).message().find("\"deadman\"") != std::string::npos);
  CHECK(post("/api/teleop/input", {{"twist", {0, 0, 0, 0, 0, 0}}, {"deadman", true}, {"gripper", 2}}).status == 400);
  CHECK(post("/api/teleop/start", {{"cancel", true}}).message().find("unknown field \"cancel\"") != std::string::npos);
  CHECK(post("/api/teleop/label", json::object()).status == 400);
  CHECK(post("/api/teleop/label", {{"skill", "no_such_skill"}}).status == 404);
}

TEST_CASE("a twist with the deadman held moves the flange along it; releasing the deadman stops the arm at once") {
  teleop_on();
  const json before = wait_for("/api/robot/pose", [](const json& p) { return p["busy"].get<bool>(); });
  const auto start = tcp(before);
  stream(input(0.05, 0, 0, true), 1200ms);
  const auto release = post("/api/teleop/input", input(0.05, 0, 0, false));
  REQUIRE(release.status == 200);
  CHECK_FALSE(release.body_json()["moving"].get<bool>());
  std::this_thread::sleep_for(200ms);
  const json stopped = get("/api/teleop");
  CHECK(stopped["arm"].value("last_stop", std::string()) == "deadman released");
  const auto a = tcp(get("/api/robot/pose"));
  std::this_thread::sleep_for(300ms);
  const auto b = tcp(get("/api/robot/pose"));
  INFO("from " << start[0] << " " << start[1] << " " << start[2] << " to " << a[0] << " " << a[1] << " " << a[2]);
  CHECK(a[0] - start[0] > 0.03);            // about 0.05 m/s for 1.2 s, less the ramp and the stream's gaps
  CHECK(a[0] - start[0] < 0.07);
  CHECK(std::abs(a[1] - start[1]) < 0.005);  // along the twist only
  CHECK(std::abs(a[2] - start[2]) < 0.005);
  for (int i = 0; i < 3; ++i) CHECK(b[static_cast<std::size_t>(i)] == Approx(a[static_cast<std::size_t>(i)]).margin(1e-9));
  teleop_off();
}

TEST_CASE("an input stream that stops is caught by the executor within its timeout, without another call") {
  teleop_on();
  stream(input(0.0, 0.0, 0.04, true), 500ms);
  // No more inputs: the executor's own control loop sees the input age pass input_timeout_s.
  const json state = wait_for("/api/teleop", [](const json& t) {
    return t["arm"].is_object() && t["arm"].value("last_stop", std::string()).rfind("input lost", 0) == 0;
  });
  CHECK(state["active"].get<bool>());  // the run goes on: the next input with the deadman moves again
  const auto a = tcp(get("/api/robot/pose"));
  std::this_thread::sleep_for(300ms);
  const auto b = tcp(get("/api/robot/pose"));
  CHECK(b[2] == Approx(a[2]).margin(1e-9));
  stream(input(0.0, 0.0, -0.04, true), 300ms);
  const auto c = tcp(wait_for("/api/robot/pose", [&](const json& p) { return tcp(p)[2] < b[2] - 0.002; }));
  CHECK(c[2] < b[2]);
  teleop_off();
}

TEST_CASE("while teleoperated, skills and robot commands find the robot busy; a second start is refused") {
  teleop_on();
  CHECK(post("/api/teleop/start", json::object()).code() == "robot_busy");
  const auto move = post("/api/robot/move", {{"position", "home"}});
  CHECK(move.status == 409);
  CHECK(move.code() == "robot_busy");
  CHECK(move.message().find("operator:teleop") != std::string::npos);
  teleop_off();
  CHECK(post("/api/teleop/end", json::object()).code() == "not_teleop");
}

TEST_CASE("a teach-in during teleoperation saves where the operator brought the arm") {
  teleop_on();
  stream(input(0.03, 0.0, 0.0, true), 400ms);
  (void)post("/api/teleop/input", input(0.03, 0.0, 0.0, false));
  std::this_thread::sleep_for(300ms);  // the telemetry of the stopped arm
  const json pose = get("/api/robot/pose");
  const auto taught = post("/api/robot/teach", {{"name", "teleop_taught"}});
  REQUIRE(taught.status == 200);
  std::ifstream in(fixture().task.dir / "named_positions.json");
  const json saved = json::parse(in)["positions"]["teleop_taught"]["joints"];
  REQUIRE(saved.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(saved[i].get<double>() == Approx(pose["joints"][i].get<double>()).margin(1e-3));
  CHECK(post("/api/robot/move", {{"position", "teleop_taught"}}).code() == "robot_busy");  // a move still is not
  teleop_off();
}

TEST_CASE("a running skill is cancelled first only when asked") {
  const auto moving = post("/api/robot/move", {{"position", "mold_above"}, {"speed", 0.05}});
  REQUIRE(moving.status == 200);
  const auto refused = post("/api/teleop/start", json::object());
  CHECK(refused.code() == "robot_busy");
  CHECK(refused.message().find("cancel_running") != std::string::npos);
  REQUIRE(post("/api/teleop/start", {{"cancel_running", true}}).status == 200);
  wait_for("/api/teleop", [](const json& t) { return t["active"].get<bool>(); });
  teleop_off();
}

TEST_CASE("a push down onto the workplace table stops the arm before it; pushing on does not move it, up does") {
  REQUIRE(post("/api/robot/move", {{"position", "mold_above"}}).status == 200);
  std::ifstream positions(fixture().task.dir / "named_positions.json");
  const json target = json::parse(positions)["positions"]["mold_above"]["joints"];
  wait_for("/api/robot/pose", [&](const json& p) {
    if (p["busy"].get<bool>() || !p["joints"].is_array()) return false;
    for (std::size_t i = 0; i < 6; ++i)
      if (std::abs(p["joints"][i].get<double>() - target[i].get<double>()) > 1e-3) return false;
    return true;
  });
  teleop_on();
  const auto start = tcp(get("/api/robot/pose"));
  json state;
  for (int i = 0; i < 300; ++i) {  // at most 6 s at 0.1 m/s
    REQUIRE(post("/api/teleop/input", input(0.0, 0.0, -0.1, true)).status == 200);
    std::this_thread::sleep_for(20ms);
    state = get("/api/teleop");
    if (state["arm"].is_object() && state["arm"].value("last_stop", std::string()).rfind("collision ahead", 0) == 0) break;
  }
  INFO(state.dump());
  REQUIRE(state["arm"].value("last_stop", std::string()).rfind("collision ahead: ", 0) == 0);
  std::this_thread::sleep_for(100ms);
  const auto stopped = tcp(get("/api/robot/pose"));
  CHECK(start[2] - stopped[2] > 0.02);  // it went down first
  stream(input(0.0, 0.0, -0.1, true), 300ms);
  std::this_thread::sleep_for(100ms);
  CHECK(tcp(get("/api/robot/pose"))[2] == Approx(stopped[2]).margin(1e-6));
  stream(input(0.0, 0.0, 0.05, true), 400ms);
  CHECK(tcp(wait_for("/api/robot/pose", [&](const json& p) { return tcp(p)[2] > stopped[2] + 0.005; }))[2] > stopped[2]);
  (void)post("/api/teleop/input", input(0.0, 0.0, 0.0, false));
  teleop_off();
}

TEST_CASE("labels open and close one intervention at a time") {
  const auto skills = get("/api/skills");
  const std::string skill = skills["skills"][0]["id"].get<std::string>();
  REQUIRE(post("/api/teleop/label", {{"skill", skill}}).status == 200);
  CHECK(wait_for("/api/teleop", [](const json& t) { return t["label"].is_object(); })["label"]["skill"] == skill);
  CHECK(post("/api/teleop/label", {{"skill", skill}}).code() == "label_open");
  std::this_thread::sleep_for(300ms);
  REQUIRE(post("/api/teleop/label", {{"end", true}}).status == 200);
  CHECK(post("/api/teleop/label", {{"end", true}}).code() == "no_label");
  CHECK(wait_for("/api/teleop", [](const json& t) { return t["interventions"].get<int>() >= 1; })["label"].is_null());
}

TEST_CASE("a stop ends teleoperation and latches it until the operator recovers the robot") {
  teleop_on();
  stream(input(0.0, 0.03, 0.0, true), 300ms);
  REQUIRE(post("/api/robot/stop", json::object()).status == 200);
  wait_for("/api/teleop", [](const json& t) { return !t["active"].get<bool>(); });
  CHECK(post("/api/teleop/input", input(0.0, 0.03, 0.0, true)).code() == "not_teleop");
  const auto latched = post("/api/teleop/start", json::object());
  CHECK(latched.code() == "stop_latched");
  REQUIRE(post("/api/robot/recover", json::object()).status == 200);
  teleop_on();
  teleop_off();
}

// Last: ends the run and reads its summary.
TEST_CASE("summary.json lists the sessions and the labeled interventions") {
  aura::test::LiveApiRun& run = fixture();
  run.end_run();
  const json& teleop = run.result.summary["teleop"];
  REQUIRE(teleop["interventions"].size() == 1);
  CHECK(teleop["interventions"][0]["end"].get<double>() - teleop["interventions"][0]["start"].get<double>() > 0.2);
  CHECK(teleop["interventions"][0]["origin"] == "api");
  REQUIRE(teleop["sessions"].size() >= 5);
  bool stopped = false;
  for (const auto& s : teleop["sessions"]) stopped = stopped || s["state"] == "cancelled";
  CHECK(stopped);  // the session the stop ended
}
