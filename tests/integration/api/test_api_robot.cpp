// The robot-level External Control API over real sockets on a real live run (a copy of
// tasks/hand_layup, so teach-in writes into a scratch folder; a generated pattern, perception
// and sound off, the bt-only engine, the prog executor's simulated UR5 made fast): every
// endpoint needs the token; a move or gripper command runs as a generated program and moves
// the simulated arm; the gates refuse with their reasons (a busy robot, a latched stop until
// recovery, joint limits, reach and collisions checked by the executor before the arm moves); teach-in
// writes the arm's joints into named_positions.json, refuses a duplicate unless replace is
// asked, and a program (the task's move_to_position skill) uses the taught name in the same run.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "../../support/temp_dir.hpp"
#include "aura/api/api.hpp"
#include "live_api_run.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace fs = std::filesystem;
using tcp = net::ip::tcp;
using nlohmann::json;

namespace {

constexpr const char* kToken = "robot-token-0123456789abcdef";

// The task is a copy (teach-in writes named_positions.json); the simulated arm is fast.
struct Fixture {
  aura::test::TempDir scratch;
  aura::test::LiveApiRun run{aura::test::copy_task_dir(AURA_SOURCE_DIR "/tasks/hand_layup", scratch.path()).string(),
                             {"workflow_config.monitors.perception.enabled=false",
                              "workflow_config.monitors.sound.enabled=false",
                              "workflow_config.decision_engine.mode=bt-only",
                              "workflow_config.skill_executors.prog.config.joint_velocity=3.1",
                              "workflow_config.skill_executors.prog.config.joint_acceleration=30",
                              "workflow_config.skill_executors.prog.config.linear_velocity=1.0",
                              "workflow_config.skill_executors.prog.config.gripper_stroke_time_s=0.1"},
                             "pattern:64x48@20:600",
                             kToken};
};

aura::test::LiveApiRun& fixture() {
  static Fixture f;
  return f.run;
}

using Response = aura::test::ApiAnswer;

Response request(http::verb method, const std::string& target, const std::string& body = "",
                 const std::string& token = kToken) {
  return aura::test::api_request(fixture().server->port(), method, target, body, token);
}

Response post(const std::string& target, const json& body) { return request(http::verb::post, target, body.dump()); }
json get(const std::string& target) { return request(http::verb::get, target).body_json(); }

template <class Pred>
json wait_for(const std::string& target, Pred pred, std::chrono::seconds limit = std::chrono::seconds(30)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  json last;
  while (std::chrono::steady_clock::now() < deadline) {
    last = get(target);
    if (pred(last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  FAIL("timed out waiting on " << target << "; last answer: " << last.dump());
  return last;
}

bool near(const json& joints, const std::vector<double>& target, double tolerance = 1e-3) {
  if (!joints.is_array() || joints.size() != target.size()) return false;
  for (std::size_t i = 0; i < target.size(); ++i)
    if (std::abs(joints[i].get<double>() - target[i]) > tolerance) return false;
  return true;
}

// Waits until the robot is idle and reports joints at `target`.
json arrive(const std::vector<double>& target) {
  return wait_for("/api/robot/pose", [&](const json& p) { return !p["busy"].get<bool>() && near(p["joints"], target); });
}

json named_joints(const std::string& name) {
  std::ifstream in(fixture().task.dir / "named_positions.json");
  return json::parse(in)["positions"][name]["joints"];
}

const std::vector<double> kHome{0.0, -1.57, 1.57, -1.57, -1.57, 0.0};
const std::vector<double> kMoldAbove{0.0, -1.3, 1.6, -1.8708, -1.5708, 0.0};
const std::vector<double> kTaught{0.2, -1.4, 1.7, -1.9, -1.5708, 0.1};

}  // namespace

TEST_CASE("every robot endpoint needs the token") {
  wait_for("/api/health", [](const json& h) { return h["cycle"].get<int>() > 3; });
  for (const char* target : {"/api/robot/move", "/api/robot/gripper", "/api/robot/teach"}) {
    CHECK(request(http::verb::post, target, R"({"position": "home"})", "").status == 401);
    CHECK(request(http::verb::post, target, R"({"position": "home"})", "wrong-token-0123456789").status == 401);
  }
  CHECK(request(http::verb::get, "/api/robot/pose", "", "").status == 401);
  CHECK(request(http::verb::get, "/api/robot/move").status == 405);
  CHECK(request(http::verb::post, "/api/robot/pose").status == 405);
  CHECK(get("/api/robot/pose")["busy"] == false);  // nothing moved
}

TEST_CASE("the pose endpoint reads joints, TCP, gripper and the named positions") {
  const json pose = wait_for("/api/robot/pose", [](const json& p) { return p["joints"].is_array(); });
  CHECK(pose["joints"].size() == 6);
  REQUIRE(pose["tcp"].is_object());
  CHECK(pose["tcp"]["position"].size() == 3);
  CHECK(pose["tcp"]["orientation"].size() == 4);
  CHECK(pose["gripper"].is_number());
  const json& names = pose["positions"];
  CHECK(std::find(names.begin(), names.end(), json("mold_above")) != names.end());
}

TEST_CASE("malformed robot bodies are refused with the field") {
  CHECK(post("/api/robot/move", {{"position", "home"}, {"joints", json::array()}}).status == 400);
  CHECK_THAT(post("/api/robot/move", json::object()).message(), Catch::Contains("exactly one target"));
  CHECK_THAT(post("/api/robot/move", {{"position", "a\nmovej(home)"}}).message(), Catch::Contains("letters, digits"));
  CHECK_THAT(post("/api/robot/move", {{"joints", {1, 2, 3}}}).message(), Catch::Contains("array of 6 numbers"));
  CHECK_THAT(post("/api/robot/move", {{"position", "home"}, {"speed", 0}}).message(), Catch::Contains("[0.01, 1]"));
  CHECK_THAT(post("/api/robot/gripper", {{"closure", 2}}).message(), Catch::Contains("[0, 1]"));
  CHECK_THAT(post("/api/robot/gripper", {{"action", "squeeze"}}).message(), Catch::Contains("\"open\" or \"close\""));
  CHECK_THAT(post("/api/robot/teach", {{"name", ""}}).message(), Catch::Contains("non-empty position name"));
  CHECK(post("/api/robot/teach", {{"name", "x"}, {"force", true}}).status == 400);
  CHECK(get("/api/robot/pose")["busy"] == false);
}

TEST_CASE("a move to a named position moves the simulated arm; the pose and TCP follow") {
  const json before = get("/api/robot/pose");
  const auto moved = post("/api/robot/move", {{"position", "mold_above"}});
  INFO(moved.body);
  REQUIRE(moved.status == 200);
  CHECK(moved.body_json()["run"].get<int>() > 0);
  CHECK(moved.body_json()["program"].dump() == R"x(["# move_to_position(mold_above): an operator's robot command (External Control API)","movej(mold_above)"])x");
  const json after = arrive(kMoldAbove);
  CHECK(after["tcp"]["position"] != before["tcp"]["position"]);
  // the run is recorded as the operator's, not as a skill
  const json robot = get("/api/robot");
  CHECK(robot["runs"].back()["skill"] == "operator:move_to_position(mold_above)");
  CHECK(robot["runs"].back()["state"] == "succeeded");
}

TEST_CASE("the gripper closes and opens") {
  REQUIRE(post("/api/robot/gripper", {{"action", "close"}}).status == 200);
  wait_for("/api/robot/pose", [](const json& p) { return !p["busy"].get<bool>() && p["gripper"].get<double>() > 0.99; });
  REQUIRE(post("/api/robot/gripper", {{"closure", 0}}).status == 200);
  wait_for("/api/robot/pose", [](const json& p) { return !p["busy"].get<bool>() && p["gripper"].get<double>() < 0.01; });
}

TEST_CASE("the executor's checks refuse a move out of the joint limits or out of reach before the arm moves") {
  const auto limits = post("/api/robot/move", {{"joints", {7.0, -1.57, 1.57, -1.57, -1.57, 0.0}}});
  INFO(limits.body);
  CHECK(limits.status == 422);
  CHECK(limits.code() == "motion_refused");
  CHECK_THAT(limits.message(), Catch::Contains("refused before the robot moved"));
  CHECK_THAT(limits.message(), Catch::Contains("limit"));
  const auto reach = post("/api/robot/move", {{"pose", {{"position", {3.0, 0.0, 0.5}}, {"orientation", {0, 1, 0, 0}}}}});
  INFO(reach.body);
  CHECK(reach.status == 422);
  CHECK(reach.code() == "motion_refused");
  // below the workplace table: the collision check of the twin's regions refuses it
  const auto collision =
      post("/api/robot/move", {{"pose", {{"position", {-0.45, -0.1, -0.05}}, {"orientation", {0, 0.7071068, 0.7071068, 0}}}},
                               {"speed", 0.2}});
  INFO(collision.body);
  CHECK(collision.status == 422);
  CHECK_THAT(collision.message(), Catch::Contains("collides with workplace"));
  const auto unknown = post("/api/robot/move", {{"position", "no_such_place"}});
  CHECK(unknown.status == 422);
  CHECK_THAT(unknown.message(), Catch::Contains("no_such_place"));
  CHECK(get("/api/robot")["busy"] == false);
  CHECK(near(get("/api/robot/pose")["joints"], kMoldAbove));  // it did not move
}

TEST_CASE("a busy robot refuses; a stop latches moves until the operator recovers") {
  REQUIRE(post("/api/robot/move", {{"position", "roller_storage"}, {"speed", 0.05}}).status == 200);
  wait_for("/api/robot/pose", [](const json& p) { return p["busy"] == true; });
  const auto busy = post("/api/robot/move", {{"position", "home"}});
  CHECK(busy.status == 409);
  CHECK(busy.code() == "robot_busy");
  CHECK_THAT(busy.message(), Catch::Contains("operator:move_to_position(roller_storage)"));
  CHECK(post("/api/robot/teach", {{"name", "while_moving"}}).code() == "robot_busy");
  // a skill trigger meets the same busy robot
  CHECK(post("/api/skills/move_to_position/execute", {{"parameters", {{"position", "home"}}}}).code() == "robot_busy");
  const auto stopped = request(http::verb::post, "/api/robot/stop");
  REQUIRE(stopped.status == 200);
  CHECK_THAT(stopped.message(), Catch::Contains("stopped 'operator:move_to_position(roller_storage)'"));
  wait_for("/api/robot/pose", [](const json& p) { return p["busy"] == false; });
  const auto latched = post("/api/robot/move", {{"position", "home"}});
  CHECK(latched.status == 409);
  CHECK(latched.code() == "stop_latched");
  CHECK_THAT(latched.message(), Catch::Contains("POST /api/robot/recover"));
  CHECK(post("/api/robot/gripper", {{"action", "close"}}).code() == "stop_latched");
  REQUIRE(request(http::verb::post, "/api/robot/recover").status == 200);
  REQUIRE(post("/api/robot/move", {{"position", "home"}}).status == 200);
  arrive(kHome);
}

TEST_CASE("teach-in saves the arm's pose, refuses a duplicate, and a program uses the taught name in the same run") {
  REQUIRE(post("/api/robot/move", {{"joints", kTaught}}).status == 200);
  arrive(kTaught);
  const auto taught = post("/api/robot/teach", {{"name", "api_taught"}});
  INFO(taught.body);
  REQUIRE(taught.status == 200);
  CHECK(taught.body_json()["saved"] == true);
  CHECK(taught.body_json()["replaced"] == false);
  CHECK(near(taught.body_json()["joints"], kTaught));
  CHECK(near(named_joints("api_taught"), kTaught));  // on disk, beside the others
  CHECK(near(named_joints("mold_above"), kMoldAbove));
  CHECK_FALSE(fs::exists(fixture().task.dir / "named_positions.json.tmp"));
  wait_for("/api/robot/pose", [](const json& p) {
    return std::find(p["positions"].begin(), p["positions"].end(), json("api_taught")) != p["positions"].end();
  });

  const auto duplicate = post("/api/robot/teach", {{"name", "api_taught"}});
  CHECK(duplicate.status == 409);
  CHECK(duplicate.code() == "duplicate_position");
  CHECK_THAT(duplicate.message(), Catch::Contains("\"replace\": true"));

  // the task's move_to_position program (movej({position})) goes to the taught name
  REQUIRE(post("/api/robot/move", {{"position", "home"}}).status == 200);
  arrive(kHome);
  const auto skill = post("/api/skills/move_to_position/execute",
                          {{"parameters", {{"position", "api_taught"}}}, {"force", true}, {"reason", "test: the taught position"}});
  INFO(skill.body);
  REQUIRE(skill.status == 200);
  arrive(kTaught);

  // replaced in place: the arm elsewhere, the same name
  REQUIRE(post("/api/robot/move", {{"position", "mold_above"}}).status == 200);
  arrive(kMoldAbove);
  const auto replaced = post("/api/robot/teach", {{"name", "api_taught"}, {"replace", true}});
  REQUIRE(replaced.status == 200);
  CHECK(replaced.body_json()["replaced"] == true);
  CHECK(near(named_joints("api_taught"), kMoldAbove));
  REQUIRE(post("/api/robot/move", {{"position", "home"}}).status == 200);
  arrive(kHome);
  REQUIRE(post("/api/robot/move", {{"position", "api_taught"}}).status == 200);
  arrive(kMoldAbove);
}

TEST_CASE("a position added to the file by hand is seen by the next program") {
  const fs::path file = fixture().task.dir / "named_positions.json";
  json document;
  {
    std::ifstream in(file);
    document = json::parse(in);
  }
  document["positions"]["by_hand"] = {{"joints", kTaught}};
  {
    std::ofstream out(file.string() + ".new");
    out << document.dump(2);
  }
  fs::rename(file.string() + ".new", file);
  REQUIRE(post("/api/robot/move", {{"position", "by_hand"}}).status == 200);
  arrive(kTaught);
}
