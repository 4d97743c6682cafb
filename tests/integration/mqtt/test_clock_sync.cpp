// Request/response clock sync of the mqtt monitor (auraplug/mqtt/clock_sync.hpp) without
// a broker: the offset and delay of one exchange, the smallest-delay exchange of the
// window as the estimate, the refusals (no such ping, a replayed or second answer, t2
// before t1, too slow), and what the measured offset changes for evidence: a sender 30 s
// ahead whose every message is 3 s late passes the arrival estimate, and is refused once
// its clock is measured.
#include <catch2/catch.hpp>

#include <cstdlib>

#include "auraplug/mqtt/clock_sync.hpp"
#include "auraplug/mqtt/config.hpp"
#include "auraplug/mqtt/remote_evidence.hpp"

using aura::mqtt_monitor::ClockSync;
using aura::mqtt_monitor::ClockSyncConfig;
using aura::mqtt_monitor::RemoteEvidence;
using aura::mqtt_monitor::RemoteEvidenceConfig;
using nlohmann::json;

namespace {

// The sender's answer to `ping`, its clock `skew` ahead of the host's: it got the ping at
// host time t1_host and answered at host time t2_host.
std::string pong(const std::string& ping, double skew, double t1_host, double t2_host) {
  const json p = json::parse(ping);
  return json{{"id", p["id"]}, {"t0", p["t0"]}, {"t1", t1_host + skew}, {"t2", t2_host + skew}}.dump();
}

}  // namespace

TEST_CASE("clock sync: one exchange gives the offset within half its delay") {
  ClockSync sync(ClockSyncConfig{1.0, 4, 0.5});
  const auto ping = sync.ping_due(1000.0);
  REQUIRE(ping);
  CHECK_FALSE(sync.ping_due(1000.5));  // every_s 1
  // The sender is 30 s ahead; 10 ms out, 2 ms in the sender, 30 ms back.
  CHECK(sync.take_pong("wearable", pong(*ping, 30.0, 1000.010, 1000.012), 1000.042) == "");
  const auto est = sync.estimate("wearable");
  REQUIRE(est);
  CHECK(est->delay_s == Approx(0.040));
  CHECK(est->offset_s == Approx(-29.990));  // the truth is -30: wrong by (30 - 10) / 2 ms
  CHECK(std::abs(est->offset_s + 30.0) <= est->delay_s / 2 + 1e-9);
  CHECK_FALSE(sync.estimate("other"));
}

TEST_CASE("clock sync: the estimate is the exchange with the smallest delay in the window") {
  ClockSync sync(ClockSyncConfig{1.0, 3, 0.5});
  double t = 1000.0;
  const auto exchange = [&](double out, double back) {
    const auto ping = sync.ping_due(t);
    REQUIRE(ping);
    REQUIRE(sync.take_pong("w", pong(*ping, -5.0, t + out, t + out), t + out + back) == "");
    t += 1.0;
  };
  exchange(0.100, 0.300);  // delay 0.4
  exchange(0.002, 0.002);  // delay 0.004: the best
  exchange(0.050, 0.050);
  CHECK(sync.estimate("w")->delay_s == Approx(0.004));
  CHECK(sync.estimate("w")->offset_s == Approx(5.0));
  exchange(0.040, 0.040);
  CHECK(sync.estimate("w")->delay_s == Approx(0.004));  // still in the window of 3
  exchange(0.030, 0.030);                                // now it has left it
  CHECK(sync.estimate("w")->delay_s == Approx(0.060));
  CHECK(sync.status()["w"]["exchanges"] == 5);
}

TEST_CASE("clock sync: answers to no ping of ours, replays and slow exchanges are refused") {
  ClockSync sync(ClockSyncConfig{1.0, 4, 0.5});
  const auto ping = sync.ping_due(1000.0);
  REQUIRE(ping);
  const json p = json::parse(*ping);
  CHECK_THAT(sync.take_pong("w", "not json", 1000.1), Catch::Contains("not a JSON object"));
  CHECK_THAT(sync.take_pong("w", json{{"id", p["id"]}, {"t0", p["t0"]}, {"t1", 1.0}}.dump(), 1000.1),
             Catch::Contains("\"t2\" is missing"));
  CHECK_THAT(sync.take_pong("w", json{{"id", 999}, {"t0", p["t0"]}, {"t1", 1.0}, {"t2", 1.0}}.dump(), 1000.1),
             Catch::Contains("answers no recent ping"));
  CHECK_THAT(sync.take_pong("w", json{{"id", p["id"]}, {"t0", 999.0}, {"t1", 1.0}, {"t2", 1.0}}.dump(), 1000.1),
             Catch::Contains("answers no recent ping"));
  CHECK_THAT(sync.take_pong("w", json{{"id", p["id"]}, {"t0", p["t0"]}, {"t1", 2.0}, {"t2", 1.0}}.dump(), 1000.1),
             Catch::Contains("\"t2\" (sent) is before \"t1\""));
  // t2 < t1 used the ping up: one answer per ping, so a correct one now finds none.
  CHECK_THAT(sync.take_pong("w", pong(*ping, 0.0, 1000.01, 1000.01), 1000.02), Catch::Contains("answers no recent ping"));
  const auto slow = sync.ping_due(1001.0);
  CHECK_THAT(sync.take_pong("w", pong(*slow, 0.0, 1001.4, 1001.4), 1001.8), Catch::Contains("over max_delay_s"));
  CHECK_FALSE(sync.estimate("w"));
  CHECK(sync.status()["w"]["refused"] == 7);
}

TEST_CASE("clock sync: a sender whose every message is late passes the arrival estimate, not the measured offset") {
  const std::string topic = "aura/cell_a/evidence/wearable";
  const auto late = [](double host_now) {  // made 3 s ago by a clock 30 s ahead
    return json{{"sent_unix_s", host_now - 3.0 + 30.0}, {"extensions", {{"wearable", {{"bpm", 70}}}}}}.dump();
  };
  RemoteEvidence guessed(RemoteEvidenceConfig{2.0, 8, std::nullopt});
  for (double t : {1000.0, 1001.0, 1002.0}) CHECK(guessed.take(topic, late(t), t).patch);  // the lag looks like clock
  CHECK(guessed.senders().at("wearable").offset_source == "arrival");

  RemoteEvidence measured(RemoteEvidenceConfig{2.0, 8, std::nullopt});
  measured.set_synced_offset("wearable", -30.0);
  const auto v = measured.take(topic, late(1000.0), 1000.0);
  CHECK_FALSE(v.patch);
  CHECK(v.age_s == Approx(3.0));
  CHECK_THAT(v.refusal, Catch::Contains("over max_age_s"));
  CHECK(measured.status()["wearable"]["offset_source"] == "sync");
  CHECK(measured.senders().at("wearable").refused_old == 1);
}

TEST_CASE("clock sync: the config's block, and a fixed offset with it is an error") {
  const json base = {{"cell", "cell_a"}};
  auto config = base;
  config["clock_sync"] = {{"every_s", 0.5}, {"window", 16}};
  const auto c = aura::mqtt_monitor::parse_config(config);
  REQUIRE(c.clock_sync);
  CHECK(c.clock_sync->every_s == 0.5);
  CHECK(c.clock_sync->window == 16);
  CHECK(c.clock_sync->max_delay_s == 0.5);
  CHECK(c.ping_topic() == "aura/cell_a/clock/ping");
  CHECK(c.pong_filters() == std::vector<std::string>{"aura/cell_a/clock/pong/+"});
  CHECK_FALSE(aura::mqtt_monitor::parse_config(base).clock_sync);
  config["clock_offset_s"] = 1.0;
  CHECK_THROWS_WITH(aura::mqtt_monitor::parse_config(config), Catch::Contains("/clock_sync") && Catch::Contains("clock_offset_s"));
}
