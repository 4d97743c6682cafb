// The mqtt monitor's message logic (auraplug/mqtt/remote_evidence.hpp, config.hpp)
// without a broker: the clock offset is the minimum delay per sender over its window, an
// old message is refused after that offset, malformed messages are refused with a reason
// naming the topic, a fixed offset is used as given, and the config reports its errors.
#include <catch2/catch.hpp>

#include <cstdlib>

#include "auraplug/mqtt/config.hpp"
#include "auraplug/mqtt/remote_evidence.hpp"

using aura::mqtt_monitor::RemoteEvidence;
using aura::mqtt_monitor::RemoteEvidenceConfig;
using nlohmann::json;

namespace {
std::string message(double sent, int bpm) {
  return json{{"sent_unix_s", sent}, {"extensions", {{"wearable", {{"bpm", bpm}}}}}}.dump();
}
}  // namespace

TEST_CASE("remote evidence: a sender 100 s behind is accepted after its offset is learnt") {
  RemoteEvidence ev(RemoteEvidenceConfig{2.0, 4, std::nullopt});
  const std::string topic = "aura/cell_a/evidence/wearable";
  // The sender's clock is 100 s behind; transit 10 ms, then 50 ms.
  auto v = ev.take(topic, message(1000.0, 70), 1100.010);
  REQUIRE(v.patch);
  CHECK(v.sender == "wearable");
  CHECK(v.offset_s == Approx(100.010));
  CHECK(v.age_s == Approx(0.0).margin(1e-9));
  CHECK_FALSE(v.patch->contains("sent_unix_s"));
  CHECK((*v.patch)["extensions"]["wearable"]["bpm"] == 70);
  v = ev.take(topic, message(1001.0, 71), 1101.050);
  REQUIRE(v.patch);
  CHECK(v.offset_s == Approx(100.010));
  CHECK(v.age_s == Approx(0.040));
  // Made 5 s before it arrived (after the offset): refused, with the reason.
  v = ev.take(topic, message(1002.0, 72), 1107.010);
  CHECK_FALSE(v.patch);
  CHECK_THAT(v.refusal, Catch::Contains("over max_age_s") && Catch::Contains(topic));
  CHECK(ev.senders().at("wearable").refused_old == 1);
  CHECK(ev.senders().at("wearable").accepted == 2);
  CHECK(ev.status()["wearable"]["clock_offset_s"].get<double>() == Approx(100.010));
}

TEST_CASE("remote evidence: the window forgets old minima; senders have their own offsets") {
  RemoteEvidence ev(RemoteEvidenceConfig{10.0, 2, std::nullopt});
  ev.take("p/c/evidence/a", message(0.5, 1), 1.0);   // delay 0.5
  ev.take("p/c/evidence/a", message(1.0, 1), 2.0);   // delay 1.0
  auto v = ev.take("p/c/evidence/a", message(2.0, 1), 3.0);  // window {1.0, 1.0}
  CHECK(v.offset_s == Approx(1.0));
  v = ev.take("p/c/evidence/b", message(2.9, 1), 3.0);
  CHECK(v.offset_s == Approx(0.1));
}

TEST_CASE("remote evidence: a fixed clock offset is applied as configured") {
  RemoteEvidence ev(RemoteEvidenceConfig{1.0, 64, 0.0});
  CHECK(ev.take("p/c/evidence/a", message(100.0, 1), 100.5).patch);
  const auto v = ev.take("p/c/evidence/a", message(100.0, 1), 102.0);  // 2 s old, no offset learnt
  CHECK_FALSE(v.patch);
  CHECK(v.age_s == Approx(2.0));
}

TEST_CASE("remote evidence: malformed messages are refused with their reason") {
  RemoteEvidence ev(RemoteEvidenceConfig{});
  const std::string topic = "aura/c/evidence/m";
  CHECK_THAT(ev.take(topic, "not json", 1.0).refusal, Catch::Contains("not JSON") && Catch::Contains(topic));
  CHECK_THAT(ev.take(topic, "[1]", 1.0).refusal, Catch::Contains("expected an object"));
  CHECK_THAT(ev.take(topic, R"({"state": {}})", 1.0).refusal, Catch::Contains("\"sent_unix_s\" is missing"));
  CHECK_THAT(ev.take(topic, R"({"sent_unix_s": "now"})", 1.0).refusal, Catch::Contains("not a number"));
  CHECK_THAT(ev.take(topic, R"({"sent_unix_s": 5})", 6.0).refusal, Catch::Contains("no evidence"));
  CHECK(ev.senders().at("m").refused_invalid == 5);
}

TEST_CASE("mqtt monitor config: defaults, topics and errors naming the field") {
  const auto c = aura::mqtt_monitor::parse_config(json{{"cell", "cell_a"}, {"prefix", "site/"}});
  CHECK(c.broker.host == "127.0.0.1");
  CHECK(c.broker.port == 1883);
  CHECK(c.topic_filters() == std::vector<std::string>{"site/cell_a/evidence/+"});
  ::setenv("AURA_TEST_MQTT_PW", "pw", 1);
  const auto e = aura::mqtt_monitor::parse_config(
      json{{"cell", "c"}, {"username", "u"}, {"password_env", "AURA_TEST_MQTT_PW"}, {"monitors", {"vlm", "hr"}}});
  CHECK(e.broker.password == "pw");
  CHECK(e.topic_filters().size() == 2);
  CHECK_THROWS_WITH(aura::mqtt_monitor::parse_config(json{{"cell", "c"}, {"password_env", "AURA_TEST_NO_SUCH_VAR"}}),
                    Catch::Contains("/password_env") && Catch::Contains("AURA_TEST_NO_SUCH_VAR"));
  CHECK_THROWS_WITH(aura::mqtt_monitor::parse_config(json{{"cell", "c"}, {"password", "x"}}),
                    Catch::Contains("/username"));
}
