// An aura-host cell whose broker listens only over TLS with require_certificate (the
// broker of tests/support/mosquitto_broker.hpp, certificates from test_certs.hpp).
// Asserted:
//  - the `mqtt` monitor, its tls files given relative to the task folder, receives remote
//    evidence through the TLS listener (evidence.jsonl, source "remote");
//  - --mqtt-publish with --mqtt-ca/--mqtt-cert/--mqtt-key publishes the run's status
//    ("running", then "finished") to a TLS subscriber, and SIGINT still ends the run with 130;
//  - a missing tls file is an error naming it: the monitor's config field under --check,
//    the flag for --mqtt-ca.
#include <catch2/catch.hpp>

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"
#include "child_process.hpp"
#include "mosquitto_broker.hpp"
#include "temp_dir.hpp"
#include "test_certs.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <class Pred>
bool eventually(Pred pred, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

bool has_bpm(const fs::path& out, int bpm) {
  std::ifstream in(out / "evidence.jsonl");
  for (std::string line; std::getline(in, line);) {
    const json row = json::parse(line, nullptr, false);
    if (row.is_object() && row.value("source", "") == "remote" &&
        row.value("/patch/extensions/wearable/bpm"_json_pointer, -1) == bpm)
      return true;
  }
  return false;
}

// A copy of hand_layup with profiles/cell_a.json (the mqtt monitor over TLS, its files in
// <task>/certs/ given relative) and profiles/broken.json (a ca_file that is not there).
fs::path task_with_tls(const fs::path& dir, int tls_port, const aura::test::TestCa& ca,
                       const aura::test::CertFiles& cert) {
  const fs::path task = dir / "hand_layup";
  fs::copy(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup", task, fs::copy_options::recursive);
  fs::create_directories(task / "profiles");
  fs::create_directories(task / "certs");
  fs::copy_file(ca.ca_file(), task / "certs" / "ca.pem");
  fs::copy_file(cert.cert_file, task / "certs" / "cell_a.pem");
  fs::copy_file(cert.key_file, task / "certs" / "cell_a.key");
  for (const auto& [name, ca_file] : {std::pair{"cell_a", "certs/ca.pem"}, std::pair{"broken", "certs/none.pem"}}) {
    json profile;
    std::ifstream(task / "task_profile.json") >> profile;
    profile["workflow_config"]["monitors"].push_back(
        {{"name", "remote"},
         {"plugin", "mqtt"},
         {"config",
          {{"port", tls_port}, {"username", "cell_a"}, {"password_env", "AURA_TEST_MQTT_PASSWORD"}, {"cell", "cell_a"},
           {"max_age_s", 5.0},
           {"tls", {{"ca_file", ca_file}, {"cert_file", "certs/cell_a.pem"}, {"key_file", "certs/cell_a.key"}}}}}});
    std::ofstream(task / "profiles" / (std::string(name) + ".json")) << profile.dump(2);
  }
  return task;
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

TEST_CASE("mqtt tls: an aura-host cell takes evidence and publishes its run over TLS") {
  aura::test::TempDir dir;
  const aura::test::TestCa ca(dir.path() / "pki", "site");
  const auto server = ca.issue("broker", true);
  const auto cell_cert = ca.issue("cell_a", false);
  const auto tool_cert = ca.issue("tools", false);
  aura::test::MosquittoBroker broker(
      {{"cell_a", "cell-secret",
        {"read aura/cell_a/evidence/#", "write aura/cell_a/decisions", "write aura/cell_a/status",
         "write aura/cell_a/snapshot"}},
       {"admin", "admin-secret", {"readwrite #"}}},
      "", aura::test::BrokerTls{ca.ca_file(), server.cert_file, server.key_file, true});
  const fs::path task = task_with_tls(dir.path(), broker.tls_port(), ca, cell_cert);
  ::setenv("AURA_TEST_MQTT_PASSWORD", "cell-secret", 1);

  // A config error names the field and the file, before anything runs.
  const auto check = aura::test::start_process(AURA_HOST_EXE, {"--task", task.string(), "--profile", "broken", "--check"},
                                               dir.path() / "check");
  CHECK(aura::test::wait_exit(check, 120) != 0);
  CHECK_THAT(aura::test::slurp(check.out) + aura::test::slurp(check.err),
             Catch::Contains("/tls/ca_file") && Catch::Contains((task / "certs/none.pem").string()));
  const std::string missing = (dir.path() / "no-ca.pem").string();
  const auto flags = aura::test::start_process(
      AURA_HOST_EXE, {"--task", task.string(), "--source", "twin", "--mqtt-publish", "127.0.0.1:1", "--mqtt-ca", missing},
      dir.path() / "flags");
  CHECK(aura::test::wait_exit(flags, 120) == 2);
  CHECK_THAT(aura::test::slurp(flags.err), Catch::Contains("--mqtt-ca") && Catch::Contains(missing));

  // The test's own TLS clients: a dashboard on the status, a wearable sending evidence.
  aura::mqtt::ClientOptions o;
  o.port = broker.tls_port();
  o.username = "admin";
  o.password = "admin-secret";
  o.reconnect_min_s = o.reconnect_max_s = 1;
  o.tls = aura::mqtt::Tls{ca.ca_file().string(), tool_cert.cert_file.string(), tool_cert.key_file.string()};
  std::mutex states_mutex;
  std::vector<std::string> states;
  aura::mqtt::Client dashboard(o, [&](const aura::mqtt::Message& m) {
    const json body = json::parse(m.payload, nullptr, false);
    std::lock_guard lock(states_mutex);
    if (body.is_object()) states.push_back(body.value("state", ""));
  });
  dashboard.subscribe("aura/cell_a/status", 1);
  dashboard.start();
  const auto seen_state = [&](const std::string& state) {
    std::lock_guard lock(states_mutex);
    return std::find(states.begin(), states.end(), state) != states.end();
  };

  const fs::path out = dir.path() / "out";
  const auto host = aura::test::start_process(
      AURA_HOST_EXE,
      {"--task", task.string(), "--profile", "cell_a", "--source", "twin", "--speed", "1", "--max-cycles", "3000",
       "--out", out.string(), "--mqtt-publish", "127.0.0.1:" + std::to_string(broker.tls_port()), "--cell", "cell_a",
       "--mqtt-user", "cell_a", "--mqtt-password-env", "AURA_TEST_MQTT_PASSWORD", "--mqtt-ca", ca.ca_file().string(),
       "--mqtt-cert", cell_cert.cert_file.string(), "--mqtt-key", cell_cert.key_file.string()},
      dir.path() / "host");
  aura::mqtt::Client wearable(o, {});
  wearable.start();
  std::atomic<bool> publishing{true};
  bool reaped = false;
  std::thread publisher([&] {
    while (publishing.load()) {
      wearable.publish("aura/cell_a/evidence/wearable",
                       json{{"sent_unix_s", unix_now()}, {"extensions", {{"wearable", {{"bpm", 71}}}}}}.dump(), 1, false);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  struct Cleanup {
    std::function<void()> f;
    ~Cleanup() { f(); }
  } cleanup{[&] {
    publishing = false;
    publisher.join();
    if (!reaped) {
      ::kill(host.pid, SIGKILL);
      aura::test::wait_exit(host, 10);
    }
  }};

  const auto log = [&] { return aura::test::slurp(host.out) + aura::test::slurp(host.err); };
  {
    INFO("host log:\n" << log());
    CHECK(eventually([&] { return has_bpm(out, 71); }, 120.0));
    CHECK(eventually([&] { return seen_state("running"); }, 60.0));
  }
  ::kill(host.pid, SIGINT);
  const int rc = aura::test::wait_exit(host, 120);
  reaped = true;
  INFO("host log:\n" << log());
  CHECK(rc == 130);
  CHECK(eventually([&] { return seen_state("finished"); }, 20.0));
}
