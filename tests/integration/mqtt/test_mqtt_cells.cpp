// Two aura-host cells on the twin and remote monitors over a real Mosquitto broker
// (issue #22): each cell's `mqtt` monitor subscribes to aura/<cell>/evidence/+; the test
// publishes for both cells as a wearable would. Asserted:
//  - each cell's evidence.jsonl holds its own remote evidence (source "remote") and never
//    the other cell's, nor a publish the broker's ACL denies;
//  - evidence older than max_age_s (after the clock offset learnt from fresh messages) is
//    refused with a logged reason and never applied; the offset is reported in
//    extensions.mqtt;
//  - killing the broker mid-run degrades the monitor (logged) without ending the run;
//    after a restart it reconnects, recovers, and new remote evidence is applied; the run
//    ends normally on SIGINT with summary.json;
//  - both runs are published (--mqtt-publish): each cell's decisions, snapshots and its
//    retained status ("running", then "finished") reach a dashboard subscribed to aura/+/...,
//    each under its own cell, through per-cell ACLs;
//  - the no-SDK example (examples/remote_monitor/publish_heart_rate.sh) reaches cell_b;
//  - with --mqtt-commands, the REST API's commands arrive as messages on
//    aura/<cell>/api/<path> and are answered on aura/<cell>/api_reply with the API's own
//    status and body, behind the broker's ACL (a stop panel may only stop; a user without
//    write rights reaches nothing), and a retained command is refused.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"
#include "mosquitto_broker.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Rows of evidence.jsonl from the mqtt monitor whose patch carries extensions.wearable.
std::vector<json> wearable_rows(const fs::path& out) {
  std::vector<json> rows;
  std::ifstream in(out / "evidence.jsonl");
  for (std::string line; std::getline(in, line);) {
    const json row = json::parse(line, nullptr, false);
    if (row.is_object() && row.value("source", "") == "remote" && row["patch"].contains("extensions") &&
        row["patch"]["extensions"].contains("wearable"))
      rows.push_back(row);
  }
  return rows;
}

bool has_bpm(const fs::path& out, int bpm) {
  for (const json& r : wearable_rows(out))
    if (r["patch"]["extensions"]["wearable"].value("bpm", -1) == bpm) return true;
  return false;
}

template <class Pred>
bool eventually(Pred pred, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

// A copy of hand_layup with profiles/<cell>.json: the task profile plus the mqtt monitor.
fs::path task_with_cells(const fs::path& dir, int port) {
  const fs::path task = dir / "hand_layup";
  fs::copy(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup", task, fs::copy_options::recursive);
  fs::create_directories(task / "profiles");
  for (const std::string cell : {"cell_a", "cell_b"}) {
    json profile;
    std::ifstream(task / "task_profile.json") >> profile;
    profile["workflow_config"]["monitors"].push_back(
        {{"name", "remote"},
         {"plugin", "mqtt"},
         {"config",
          {{"port", port}, {"username", cell}, {"password_env", "AURA_TEST_MQTT_PASSWORD"}, {"cell", cell},
           {"max_age_s", 1.5}, {"connect_grace_s", 0.3}, {"status_every_s", 0.5}}}});
    std::ofstream(task / "profiles" / (cell + ".json")) << profile.dump(2);
  }
  return task;
}

pid_t start_host(const fs::path& task, const std::string& cell, const fs::path& out, const fs::path& log, int port,
                 const std::vector<std::string>& extra = {}) {
  const std::string broker = "127.0.0.1:" + std::to_string(port);
  std::vector<std::string> args = {AURA_HOST_EXE, "--task", task.string(), "--profile", cell, "--source", "twin",
                                   "--speed", "1", "--max-cycles", "3000", "--out", out.string(),
                                   "--mqtt-publish", broker, "--cell", cell, "--mqtt-user", cell,
                                   "--mqtt-password-env", "AURA_TEST_MQTT_PASSWORD", "--mqtt-snapshot-every", "0.5"};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t child = ::fork();
  if (child != 0) return child;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, 1);
  ::dup2(fd, 2);
  ::setenv("AURA_TEST_MQTT_PASSWORD", "cell-secret", 1);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(AURA_HOST_EXE, argv.data());
  ::_exit(127);
}

int stop_host(pid_t child) {
  ::kill(child, SIGINT);
  int status = 0;
  for (int i = 0; i < 1200 && ::waitpid(child, &status, WNOHANG) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (::waitpid(child, &status, WNOHANG) == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
    return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace

TEST_CASE("mqtt: two aura-host cells get their own remote evidence, survive a broker restart") {
  // Each cell reads its own evidence and writes its own published run; the dashboard reads all.
  auto cell_rights = [](const std::string& cell) {
    return std::vector<std::string>{"read aura/" + cell + "/evidence/#", "write aura/" + cell + "/decisions",
                                    "write aura/" + cell + "/status", "write aura/" + cell + "/snapshot"};
  };
  aura::test::MosquittoBroker broker({{"cell_a", "cell-secret", cell_rights("cell_a")},
                                      {"cell_b", "cell-secret", cell_rights("cell_b")},
                                      {"dashboard", "dash-secret", {"read aura/#"}},
                                      {"wearable", "hr-secret", {"write aura/cell_a/evidence/#",
                                                                 "write aura/cell_b/evidence/wearable"}}});
  aura::test::TempDir dir;
  const fs::path task = task_with_cells(dir.path(), broker.port());
  const fs::path out_a = dir.path() / "a", out_b = dir.path() / "b";
  // A site dashboard following both published runs.
  std::mutex seen_mutex;
  std::map<std::string, std::vector<json>> seen;  // topic -> bodies
  aura::mqtt::ClientOptions d;
  d.port = broker.port();
  d.username = "dashboard";
  d.password = "dash-secret";
  aura::mqtt::Client dashboard(d, [&](const aura::mqtt::Message& m) {
    std::lock_guard lock(seen_mutex);
    seen[m.topic].push_back(json::parse(m.payload, nullptr, false));
  });
  for (const char* leaf : {"decisions", "status", "snapshot"}) dashboard.subscribe(std::string("aura/+/") + leaf, 1);
  dashboard.start();
  auto seen_on = [&](const std::string& topic, const std::function<bool(const json&)>& pred) {
    std::lock_guard lock(seen_mutex);
    for (const json& body : seen[topic])
      if (pred(body)) return true;
    return false;
  };
  const auto any = [](const json&) { return true; };
  const auto state_is = [](const std::string& state) {
    return [state](const json& b) { return b.is_object() && b.value("state", "") == state; };
  };

  const pid_t host_a = start_host(task, "cell_a", out_a, dir.path() / "a.log", broker.port());
  const pid_t host_b = start_host(task, "cell_b", out_b, dir.path() / "b.log", broker.port());

  aura::mqtt::ClientOptions o;
  o.port = broker.port();
  o.username = "wearable";
  o.password = "hr-secret";
  o.reconnect_min_s = o.reconnect_max_s = 1;
  aura::mqtt::Client wearable(o, {});
  wearable.start();
  std::atomic<int> bpm_a{71};
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    while (publishing.load()) {
      const double now = unix_now();
      auto msg = [&](int bpm, double sent) {
        return json{{"sent_unix_s", sent}, {"extensions", {{"wearable", {{"bpm", bpm}}}}}}.dump();
      };
      wearable.publish("aura/cell_a/evidence/wearable", msg(bpm_a.load(), now), 1, false);
      wearable.publish("aura/cell_b/evidence/wearable", msg(82, now), 1, false);
      wearable.publish("aura/cell_b/evidence/vlm", msg(99, now), 1, false);          // outside the ACL
      wearable.publish("aura/cell_a/evidence/wearable", msg(55, now - 30.0), 1, false);  // 30 s old
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  struct Cleanup {
    std::function<void()> f;
    ~Cleanup() { f(); }
  } cleanup{[&] {
    publishing = false;
    if (publisher.joinable()) publisher.join();
  }};

  // Phase 1: each cell gets its own evidence.
  REQUIRE(eventually([&] { return has_bpm(out_a, 71) && has_bpm(out_b, 82); }, 120.0));
  // Both runs are published: decisions, the retained status, snapshots.
  for (const std::string cell : {"cell_a", "cell_b"}) {
    CHECK(eventually([&] { return seen_on("aura/" + cell + "/decisions", any); }, 60.0));
    CHECK(eventually([&] { return seen_on("aura/" + cell + "/snapshot", any); }, 60.0));
    CHECK(eventually([&] { return seen_on("aura/" + cell + "/status", state_is("running")); }, 60.0));
  }
  // The no-SDK example publisher (examples/remote_monitor) reaches cell_b the same way.
  const std::string example = "printf '64\\n' | AURA_MQTT_PORT=" + std::to_string(broker.port()) +
                              " AURA_MQTT_USER=wearable AURA_MQTT_PASSWORD=hr-secret AURA_CELL=cell_b sh " +
                              AURA_SOURCE_DIR + "/examples/remote_monitor/publish_heart_rate.sh";
  REQUIRE(std::system(example.c_str()) == 0);
  REQUIRE(eventually([&] { return has_bpm(out_b, 64); }, 60.0));

  // Phase 2: the broker dies; the monitor degrades and the runs go on.
  broker.kill();
  REQUIRE(eventually([&] { return slurp(dir.path() / "a.log").find("'remote' is degraded") != std::string::npos; },
                     60.0));
  bpm_a = 72;  // published only once the broker is back
  broker.start();
  REQUIRE(eventually([&] { return has_bpm(out_a, 72); }, 60.0));
  REQUIRE(eventually([&] { return slurp(dir.path() / "a.log").find("'remote' recovered") != std::string::npos; },
                     60.0));
  cleanup.f();
  cleanup.f = [] {};

  // SIGINT: 128 + 2, a normal end of a live run; otherwise the end of the host's log says why.
  auto log_tail = [&](const std::string& name) {
    const std::string log = slurp(dir.path() / name);
    return log.substr(log.size() > 4000 ? log.size() - 4000 : 0);
  };
  const int rc_a = stop_host(host_a), rc_b = stop_host(host_b);
  {
    INFO("a.log ends:\n" << log_tail("a.log"));
    CHECK(rc_a == 130);
  }
  {
    INFO("b.log ends:\n" << log_tail("b.log"));
    CHECK(rc_b == 130);
  }
  for (const std::string cell : {"cell_a", "cell_b"}) {
    CHECK(eventually([&] { return seen_on("aura/" + cell + "/status", state_is("finished")); }, 30.0));
    std::lock_guard lock(seen_mutex);
    for (const json& body : seen["aura/" + cell + "/decisions"]) {
      CHECK(body.value("cell", "") == cell);
      CHECK(body["decision"].is_string());  // the decisions.jsonl row: WAIT, EXECUTE_ACTION, ...
    }
    for (const json& body : seen["aura/" + cell + "/snapshot"]) CHECK(body.is_object());
  }
  const std::string log_a = slurp(dir.path() / "a.log");
  CHECK_THAT(log_a, Catch::Contains("over max_age_s"));

  for (const json& r : wearable_rows(out_a)) {
    const int bpm = r["patch"]["extensions"]["wearable"]["bpm"];
    CHECK((bpm == 71 || bpm == 72));  // never cell_b's 82, the denied 99 or the old 55
  }
  for (const json& r : wearable_rows(out_b)) {
    const int bpm = r["patch"]["extensions"]["wearable"]["bpm"];
    CHECK((bpm == 82 || bpm == 64));  // its own and the example's, never cell_a's
  }

  const json summary = json::parse(slurp(out_a / "summary.json"));
  INFO(summary["monitors"].dump());
  const json& remote = summary["monitors"]["remote"];
  CHECK(remote["degradations"].get<int>() >= 1);
  CHECK(remote["degraded"] == false);
  // The status evidence reports the sender's clock offset (loopback: near zero).
  bool offset_seen = false;
  std::ifstream in(out_a / "evidence.jsonl");
  for (std::string line; std::getline(in, line);) {
    const json row = json::parse(line, nullptr, false);
    if (!row.is_object() || row.value("source", "") != "remote") continue;
    const json* mqtt = row["patch"].contains("extensions") && row["patch"]["extensions"].contains("mqtt")
                           ? &row["patch"]["extensions"]["mqtt"]
                           : nullptr;
    if (mqtt && mqtt->contains("senders") && (*mqtt)["senders"].contains("wearable")) {
      const double offset = (*mqtt)["senders"]["wearable"]["clock_offset_s"];
      CHECK(std::abs(offset) < 1.0);
      CHECK((*mqtt)["senders"]["wearable"]["refused_old"].get<int>() >= 1);
      offset_seen = true;
    }
  }
  CHECK(offset_seen);
}

TEST_CASE("mqtt: the REST API's commands over MQTT, behind the broker's ACL") {
  const std::string cell = "cell_a";
  aura::test::MosquittoBroker broker(
      {{cell, "cell-secret",
        {"read aura/cell_a/api/#", "read aura/cell_a/evidence/#", "write aura/cell_a/api_reply", "write aura/cell_a/decisions",
         "write aura/cell_a/status", "write aura/cell_a/snapshot"}},
       {"operator", "op-secret", {"write aura/cell_a/api/#", "read aura/cell_a/api_reply"}},
       {"panel", "panel-secret", {"write aura/cell_a/api/robot/stop", "read aura/cell_a/api_reply"}},
       {"intruder", "in-secret", {"read aura/cell_a/api_reply"}}});
  aura::test::TempDir dir;
  const fs::path task = task_with_cells(dir.path(), broker.port());
  const fs::path out = dir.path() / "out";

  std::mutex replies_mutex;
  std::vector<json> replies;  // every api_reply, as the operator sees it
  auto client = [&](const std::string& user, const std::string& password) {
    aura::mqtt::ClientOptions o;
    o.port = broker.port();
    o.username = user;
    o.password = password;
    auto c = std::make_unique<aura::mqtt::Client>(o, [&](const aura::mqtt::Message& m) {
      std::lock_guard lock(replies_mutex);
      replies.push_back(json::parse(m.payload, nullptr, false));
    });
    c->subscribe("aura/cell_a/api_reply", 1);
    c->start();
    return c;
  };
  auto op = client("operator", "op-secret");
  aura::mqtt::ClientOptions quiet;
  quiet.port = broker.port();
  quiet.username = "panel";
  quiet.password = "panel-secret";
  aura::mqtt::Client panel(quiet, {});
  panel.start();
  quiet.username = "intruder";
  quiet.password = "in-secret";
  aura::mqtt::Client intruder(quiet, {});
  intruder.start();
  auto reply_to = [&](const json& id) -> std::optional<json> {
    std::lock_guard lock(replies_mutex);
    for (const json& r : replies)
      if (r.is_object() && r.value("request_id", json()) == id) return r;
    return std::nullopt;
  };
  auto send = [&](aura::mqtt::Client& c, const std::string& path, json body, const json& id, bool retain = false) {
    body["request_id"] = id;
    return c.publish("aura/cell_a/api/" + path, body.dump(), 1, retain);
  };
  auto answered = [&](const json& id, double seconds) {
    std::optional<json> r;
    eventually([&] { return (r = reply_to(id)).has_value(); }, seconds);
    return r;
  };
  auto log = [&] { return slurp(dir.path() / "host.log"); };

  // A retained stop on the broker before the host starts: its subscription gets it from
  // the broker's store, which must never act.
  REQUIRE(eventually([&] { return op->connected(); }, 30.0));
  REQUIRE(send(*op, "robot/stop", json::object(), "retained", true));
  const pid_t host = start_host(task, cell, out, dir.path() / "host.log", broker.port(), {"--mqtt-commands"});
  struct KillOnFailure {
    pid_t pid;
    ~KillOnFailure() {
      if (pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  } guard{host};

  // The API's own checks: an unknown field is 400 malformed_body. Sent until the host has
  // subscribed (it answers nothing before).
  std::optional<json> first;
  for (int i = 0; i < 240 && !first; ++i) {
    if (op->connected()) send(*op, "utterance", {{"text", "hello"}, {"bogus", 1}}, "ping-" + std::to_string(i));
    first = answered("ping-" + std::to_string(i), 0.5);
  }
  if (!first) FAIL("no answer on aura/cell_a/api_reply; host.log:\n" << log());
  CHECK((*first)["path"] == "/api/utterance");
  CHECK((*first)["status"] == 400);
  CHECK((*first)["reply"]["error"]["code"] == "malformed_body");
  CHECK_THAT((*first)["reply"]["error"]["message"].get<std::string>(), Catch::Contains("unknown field \"bogus\""));

  // A queued command, answered once the cycle has carried it out.
  REQUIRE(send(*op, "utterance", {{"text", "bring the roller"}, {"source", "operator_panel"}}, 1));
  const auto said = answered(1, 30.0);
  if (!said) FAIL("the utterance was not answered; host.log:\n" << log());
  CHECK((*said)["status"] == 200);
  CHECK_THAT((*said)["reply"]["message"].get<std::string>(), Catch::Contains("utterance"));
  // An unknown skill: the API's 404.
  REQUIRE(send(*op, "skills/no_such_skill/execute", json::object(), "unknown"));
  const auto unknown = answered("unknown", 30.0);
  REQUIRE(unknown);
  CHECK((*unknown)["status"] == 404);
  CHECK((*unknown)["reply"]["error"]["code"] == "unknown_skill");
  // The retained stop was refused when the subscription delivered it.
  const auto retained = answered("retained", 30.0);
  REQUIRE(retained);
  INFO(retained->dump());
  CHECK((*retained)["status"] == 409);
  CHECK((*retained)["reply"]["error"]["code"] == "retained");

  // The ACL: the intruder may publish nothing, the panel only a stop.
  send(intruder, "robot/stop", json::object(), "intruder");
  send(panel, "utterance", {{"text", "from the panel"}}, "panel-utterance");
  REQUIRE(send(panel, "robot/stop", json::object(), "panel-stop"));
  const auto stopped = answered("panel-stop", 30.0);
  REQUIRE(stopped);
  INFO(stopped->dump());
  CHECK((*stopped)["status"] == 200);
  const std::string message = (*stopped)["reply"].value("message", "");
  CHECK((message == "the robot was idle" || message.rfind("stopped '", 0) == 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // after the panel's answer, nothing else came
  CHECK(!reply_to("intruder"));
  CHECK(!reply_to("panel-utterance"));

  const int rc = stop_host(host);
  guard.pid = 0;
  INFO("host.log:\n" << log());
  CHECK(rc == 130);
  const json summary = json::parse(slurp(out / "summary.json"));
  int api_stops = 0;
  for (const auto& stop : summary["safety"]["stops"])
    if (stop["origin"] == "operator" && stop["reason"] == "MQTT aura/cell_a/api/robot/stop") ++api_stops;
  CHECK(api_stops == 1);  // the panel's, not the intruder's nor the retained one
  const std::string events = slurp(out / "evidence.jsonl");
  CHECK(events.find("bring the roller") != std::string::npos);
  CHECK(events.find("from the panel") == std::string::npos);
}
