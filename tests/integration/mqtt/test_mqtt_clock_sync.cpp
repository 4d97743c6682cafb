// Request/response clock sync end to end: the real `mqtt` monitor plugin (loaded as the
// host loads it) against a real Mosquitto broker, and the no-SDK example
// examples/remote_monitor/answer_clock_pings.sh playing a wearable whose clock is 30 s
// ahead. Asserted:
//  - the monitor's pings are answered through the broker's ACL, and the status it emits
//    (extensions.mqtt.clock_sync) holds the sender's offset, -30 s within half the
//    measured delay;
//  - with the measured offset, evidence made 3 s before it was sent is refused as old
//    (the arrival estimate would have taken the lag for clock error), and fresh evidence
//    is applied, its sender's offset_source "sync".
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "child_process.hpp"
#include "mosquitto_broker.hpp"
#include "temp_dir.hpp"

using nlohmann::json;

namespace {

double unix_now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

// The last extensions.mqtt status the monitor emitted, or null.
json last_status(const aura::plugin::DefaultHostServices& services) {
  json out;
  for (const auto& e : services.evidence())
    if (e.patch.contains("extensions") && e.patch["extensions"].contains("mqtt")) out = e.patch["extensions"]["mqtt"];
  return out;
}

bool has_bpm(const aura::plugin::DefaultHostServices& services, int bpm) {
  for (const auto& e : services.evidence())
    if (e.patch.value("/extensions/wearable/bpm"_json_pointer, -1) == bpm) return true;
  return false;
}

}  // namespace

TEST_CASE("mqtt clock sync: a wearable 30 s ahead is measured, and its late evidence refused") {
  aura::test::MosquittoBroker broker({{"cell_a", "cell-secret",
                                       {"read aura/cell_a/evidence/#", "write aura/cell_a/clock/ping",
                                        "read aura/cell_a/clock/pong/#"}},
                                      {"wearable", "hr-secret",
                                       {"write aura/cell_a/evidence/wearable", "read aura/cell_a/clock/ping",
                                        "write aura/cell_a/clock/pong/wearable"}}});
  aura::test::TempDir dir;
  const std::string answerer = std::string(AURA_SOURCE_DIR) + "/examples/remote_monitor/answer_clock_pings.sh";
  // setsid: its own process group, so that the pipeline it runs is ended with it.
  auto pings = aura::test::start_process(
      "/usr/bin/setsid",
      {"/bin/sh", "-c",
       "AURA_MQTT_PORT=" + std::to_string(broker.port()) +
           " AURA_MQTT_USER=wearable AURA_MQTT_PASSWORD=hr-secret AURA_CELL=cell_a AURA_CLOCK_SKEW_S=30 exec sh " +
           answerer},
      dir.path() / "pings");

  aura::plugin::DefaultHostServices services;
  const auto plugin = aura::plugin::load_plugin_library(
      std::string(AURA_BINARY_DIR) + "/lib/aura/plugins/aura_mqtt.so", "mqtt");
  aura::plugin::MonitorInstance monitor(plugin, "remote",
                                        {{"port", broker.port()},
                                         {"username", "cell_a"},
                                         {"password", "cell-secret"},
                                         {"cell", "cell_a"},
                                         {"max_age_s", 2.0},
                                         {"status_every_s", 0.1},
                                         {"clock_sync", {{"every_s", 0.2}}}},
                                        services);
  monitor.start();
  std::vector<std::uint8_t> pixel(3, 0);
  aura::plugin::FrameView frame;
  frame.width = frame.height = 1;
  frame.stride = 3;
  frame.stream = "workspace";
  frame.data = pixel.data();
  // on_frame sends the pings when due and reports; wait for a measured offset.
  json sync;
  for (int i = 0; i < 600; ++i) {
    monitor.on_frame(frame);
    const json status = last_status(services);
    if (status.contains("clock_sync") && status["clock_sync"].contains("wearable") &&
        status["clock_sync"]["wearable"]["exchanges"].get<int>() >= 3) {
      sync = status["clock_sync"]["wearable"];
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  INFO(aura::test::slurp(pings.err));
  REQUIRE(sync.is_object());
  INFO(sync.dump());
  const double offset = sync["offset_s"].get<double>(), delay = sync["delay_s"].get<double>();
  CHECK(delay >= 0.0);
  CHECK(delay < 0.5);
  CHECK(std::abs(offset + 30.0) <= delay / 2.0 + 1e-3);

  // The wearable's evidence, stamped by its clock (30 s ahead).
  aura::mqtt::ClientOptions o;
  o.port = broker.port();
  o.username = "wearable";
  o.password = "hr-secret";
  aura::mqtt::Client wearable(o, {});
  wearable.start();
  for (int i = 0; i < 500 && !wearable.connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(wearable.connected());
  const auto evidence = [](double sent, int bpm) {
    return json{{"sent_unix_s", sent}, {"extensions", {{"wearable", {{"bpm", bpm}}}}}}.dump();
  };
  REQUIRE(wearable.publish("aura/cell_a/evidence/wearable", evidence(unix_now() + 30.0 - 3.0, 61), 1, false));
  REQUIRE(wearable.publish("aura/cell_a/evidence/wearable", evidence(unix_now() + 30.0, 62), 1, false));
  json sender;
  for (int i = 0; i < 200 && !has_bpm(services, 62); ++i) {
    monitor.on_frame(frame);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  CHECK(has_bpm(services, 62));
  CHECK_FALSE(has_bpm(services, 61));
  for (int i = 0; i < 50; ++i) {  // the next status has both counted
    monitor.on_frame(frame);
    sender = last_status(services)["senders"]["wearable"];
    if (sender.is_object() && sender["accepted"] == 1 && sender["refused_old"] == 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  INFO(sender.dump());
  CHECK(sender["offset_source"] == "sync");
  CHECK(sender["refused_old"] == 1);
  CHECK(sender["accepted"] == 1);
  monitor.stop();
  ::kill(-pings.pid, SIGTERM);
  aura::test::wait_exit(pings, 10.0);
}
