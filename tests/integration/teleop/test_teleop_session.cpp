// A teleoperated session recorded the way the paper's ground truth is made (docs/teleop.md):
// a real aura-host on the workspace twin with its engine off, a SpaceMouse through the real
// libspnav from a fake spacenavd, the REST API to switch the controller and to label:
//  - the SpaceMouse's deflection moves the simulated flange along +x, button 0 closes the
//    gripper, button 1 ends the labeled intervention;
//  - the daemon hanging up while the cap is deflected stops the arm at once;
//  - the recording's annotations.json holds the labeled intervention, session.jsonl the
//    mode switches, signals.h5 the arm's motion; the episode replays through --source DIR
//    and aura-eval scores the replay against the labels.
#include <catch2/catch.hpp>

#include <signal.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "fake_spacenavd.hpp"
#include "h5_read.hpp"
#include "live_api_run.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
namespace http = boost::beast::http;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

const std::string kTask = std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup";
constexpr const char* kToken = "teleop-session-token-0123456789";
constexpr const char* kSkill = "move_resin_to_workplace";

struct Session {
  std::uint16_t port = 0;
  aura::test::ApiAnswer post(const std::string& target, const json& body) const {
    return aura::test::api_request(port, http::verb::post, target, body.dump(), kToken);
  }
  json get(const std::string& target) const {
    return aura::test::api_request(port, http::verb::get, target, "", kToken).body_json();
  }
  template <class Pred>
  json wait_for(const std::string& target, Pred pred, std::chrono::seconds limit = 20s) const {
    const json last = aura::test::poll_json(port, target, kToken, pred, limit);
    if (!pred(last)) FAIL("timed out waiting on " << target << "; last answer: " << last.dump());
    return last;
  }
  // The flange position and the run time (s) of the snapshot it comes from.
  std::array<double, 4> tcp() const {
    const json pose = get("/api/robot/pose");
    const json& p = pose["tcp"]["position"];
    return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), pose["t"].get<double>()};
  }
};

// The port aura-host printed ("  api:       http://127.0.0.1:PORT ..."), waiting for it.
std::uint16_t api_port(const aura::test::ChildProcess& host) {
  const std::regex line("api: +http://127\\.0\\.0\\.1:([0-9]+)");
  for (int i = 0; i < 1500; ++i) {
    std::smatch m;
    const std::string out = aura::test::slurp(host.out);
    if (std::regex_search(out, m, line)) return static_cast<std::uint16_t>(std::stoi(m[1]));
    std::this_thread::sleep_for(20ms);
  }
  FAIL("aura-host printed no API address; stderr:\n" << aura::test::slurp(host.err));
  return 0;
}

// Between two tcp() readings: of the position only.
double distance(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

double ascore(const std::string& text) {
  std::smatch m;
  REQUIRE(std::regex_search(text, m, std::regex("A-Score ([0-9.]+)")));
  return std::stod(m[1]);
}

}  // namespace

TEST_CASE("a SpaceMouse-teleoperated, labeled session records an episode that replays and scores against its labels") {
  aura::test::TempDir tmp;
  aura::test::FakeSpacenavd daemon;
  const fs::path rec = tmp.path() / "rec";
  ::setenv("AURA_TEST_TELEOP_TOKEN", kToken, 1);
  const aura::test::ChildProcess host = aura::test::start_process(
      AURA_HOST_EXE,
      {"--task", kTask, "--speed", "1", "--intent", "oracle", "--record", rec.string(), "--http", "127.0.0.1:0",
       "--http-token-env", "AURA_TEST_TELEOP_TOKEN", "--spacemouse", daemon.socket_path(), "--set",
       "workflow_config.decision_engine.enabled=false", "--set",
       "workflow_config.skill_executors.prog.config.evidence_rate_hz=50"},
      tmp.path() / "host");
  Session s{api_port(host)};
  INFO(aura::test::slurp(host.err));
  REQUIRE(daemon.wait_for([](const auto& clients) { return !clients.empty() && clients.back().name == "aura"; }));

  REQUIRE(s.post("/api/teleop/start", json::object()).status == 200);
  s.wait_for("/api/teleop", [](const json& t) { return t["mode"] == "teleop"; });
  REQUIRE(s.post("/api/teleop/label", {{"skill", kSkill}}).status == 200);

  // Full deflection pushing the cap away: +x of the base at the SpaceMouse's 0.1 m/s.
  const auto start = s.tcp();
  REQUIRE(daemon.send_motion({0, 0, 350, 0, 0, 0}, 8) == 1);
  std::this_thread::sleep_for(1000ms);
  REQUIRE(daemon.send_motion({0, 0, 0, 0, 0, 0}, 8) == 1);
  std::this_thread::sleep_for(400ms);
  const auto moved = s.tcp();
  const double run_s = moved[3] - start[3];
  INFO("moved by " << moved[0] - start[0] << " " << moved[1] - start[1] << " " << moved[2] - start[2] << " in "
                   << run_s << " s of run time");
  // 0.1 m/s for 1 s of wall time (1.4 s to this reading). Under a loaded sanitizer build the
  // twin's paced clock lags the wall and catches up, and the zero may come late (0.244 m
  // was seen in 1.4 s of wall time), so the speed is bounded in the run's own time: never
  // above the SpaceMouse's 0.1 m/s (the executor's maximum, 0.25 m/s, would break it).
  CHECK(moved[0] - start[0] > 0.02);
  CHECK(moved[0] - start[0] < 0.1 * run_s + 0.01);
  CHECK(std::abs(moved[1] - start[1]) < 0.01);
  CHECK(std::abs(moved[2] - start[2]) < 0.01);

  // Button 0 closes the gripper; button 1 ends the labeled intervention.
  daemon.send_button(0, true);
  daemon.send_button(0, false);
  s.wait_for("/api/robot/pose", [](const json& p) { return p["gripper"].is_number() && p["gripper"].get<double>() > 0.9; });
  daemon.send_button(1, true);
  daemon.send_button(1, false);
  s.wait_for("/api/teleop", [](const json& t) { return t["label"].is_null() && t["interventions"].get<int>() == 1; });

  // The daemon dies while the cap is deflected: the lost connection releases the deadman.
  REQUIRE(daemon.send_motion({0, 350, 0, 0, 0, 0}, 8) == 1);  // up: +z
  s.wait_for("/api/teleop", [](const json& t) { return t["arm"].is_object() && t["arm"].value("moving", false); });
  daemon.close_clients();
  const json stopped = s.wait_for("/api/teleop", [](const json& t) { return t["arm"].is_object() && t["arm"].contains("last_stop"); });
  INFO("GET /api/teleop: " << stopped.dump());
  CHECK(stopped["arm"]["last_stop"] == "deadman released");
  std::this_thread::sleep_for(100ms);
  const auto a = s.tcp();
  std::this_thread::sleep_for(300ms);
  CHECK(distance(s.tcp(), a) < 1e-9);

  ::kill(host.pid, SIGINT);
  REQUIRE(aura::test::wait_exit(host, 60) == 130);
  const std::string log = aura::test::slurp(host.out) + aura::test::slurp(host.err);
  CHECK(log.find("SpaceMouse: connection to spacenavd at " + daemon.socket_path() + " lost") != std::string::npos);
  CHECK(log.find("the arm is stopped and no more input is read") != std::string::npos);

  const json annotations = json::parse(aura::test::slurp(rec / "annotations.json"));
  REQUIRE(annotations["interventions"].size() == 1);
  const json& labeled = annotations["interventions"][0];
  CHECK(labeled["skill"] == kSkill);
  CHECK(labeled["end"].get<double>() - labeled["start"].get<double>() > 0.3);  // about 1.5 s of wall time
  const std::string session = aura::test::slurp(rec / "session.jsonl");
  CHECK(session.find("\"teleop_started\"") != std::string::npos);
  CHECK(session.find("\"intervention_label_start\"") != std::string::npos);
  const auto q = aura::test::read_h5(rec / "signals.h5", "/robot/joint_positions");
  REQUIRE(q.values.size() >= 12);
  double moved_rad = 0.0;
  for (std::size_t i = 0; i + 6 <= q.values.size(); i += 6)
    for (std::size_t j = 0; j < 6; ++j) moved_rad = std::max(moved_rad, std::abs(q.values[i + j] - q.values[j]));
  CHECK(moved_rad > 0.05);

  const aura::test::ChildProcess replay = aura::test::start_process(
      AURA_HOST_EXE,
      {"--task", kTask, "--source", rec.string(), "--set", "workflow_config.monitors.replay.enabled=true", "--set",
       "workflow_config.monitors.replay.config.from=events", "--offline", "blocking", "--out", (tmp.path() / "replay").string()},
      tmp.path() / "replay");
  REQUIRE(aura::test::wait_exit(replay, 300) == 0);
  const aura::test::ChildProcess eval = aura::test::start_process(
      AURA_EVAL_EXE,
      {"score", "--gt", (rec / "annotations.json").string(), "--pred", (tmp.path() / "replay" / "predicted_track.json").string()},
      tmp.path() / "eval");
  REQUIRE(aura::test::wait_exit(eval, 60) == 0);
  INFO(aura::test::slurp(eval.out));
  const double score = ascore(aura::test::slurp(eval.out));
  CHECK(score >= 0.0);
  CHECK(score <= 1.0);
}
