// TLS to the broker (aura/mqtt/client.hpp ClientOptions::tls) against a real Mosquitto
// broker with a TLS listener (tests/support/mosquitto_broker.hpp) and certificates the
// test makes with openssl (tests/support/test_certs.hpp). Asserted:
//  - a client trusting the broker's CA connects, publishes and receives on the TLS port;
//  - a client trusting another CA (or only the system's CAs) never connects, and the
//    reason is the failed certificate verification;
//  - a plain client on the TLS port never connects;
//  - a broker certificate that does not name the host is refused, unless `insecure`;
//  - with require_certificate a client without a certificate is refused, one with a
//    certificate from the CA connects;
//  - unusable files (missing, not PEM, a key that is not the certificate's, one without
//    the other) are errors naming the field and the file, from the client and from the
//    mqtt monitor's config, whose relative files resolve against the task folder.
#include <catch2/catch.hpp>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "aura/mqtt/client.hpp"
#include "auraplug/mqtt/config.hpp"
#include "mosquitto_broker.hpp"
#include "mqtt_inbox.hpp"
#include "temp_dir.hpp"
#include "test_certs.hpp"

using aura::mqtt::Client;
using aura::mqtt::ClientOptions;
using aura::mqtt::ConnectionEvent;
using aura::mqtt::Message;
using aura::mqtt::Tls;
using aura::test::BrokerTls;
using aura::test::MosquittoBroker;
using aura::test::TestCa;

namespace {

using Inbox = aura::test::MqttInbox;

// The broker's CA, its server certificate, a client certificate, and another CA.
struct Pki {
  aura::test::TempDir dir;
  TestCa ca{dir.path() / "aura", "aura"};
  TestCa other{dir.path() / "other", "other"};
  aura::test::CertFiles server = ca.issue("broker", true);
  aura::test::CertFiles client = ca.issue("cell_a", false);

  BrokerTls broker_tls(bool require_certificate = false) const {
    return {ca.ca_file(), server.cert_file, server.key_file, require_certificate};
  }
};

Tls trusting(const std::filesystem::path& ca_file) {
  Tls tls;
  tls.ca_file = ca_file.string();
  return tls;
}

ClientOptions options(int port, std::optional<Tls> tls) {
  ClientOptions o;
  o.port = port;
  o.username = "admin";
  o.password = "admin-secret";
  o.reconnect_min_s = o.reconnect_max_s = 1;
  o.tls = std::move(tls);
  return o;
}

std::vector<aura::test::BrokerUser> users() { return {{"admin", "admin-secret", {"readwrite #"}}}; }

bool connected_within(Client& c, double seconds = 20.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!c.connected()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

TEST_CASE("mqtt tls: a client trusting the broker's CA publishes and receives over TLS") {
  Pki pki;
  MosquittoBroker broker(users(), "", pki.broker_tls());
  Inbox inbox;
  Client sub(options(broker.tls_port(), trusting(pki.ca.ca_file())), inbox.on_message(), inbox.on_connection());
  sub.subscribe("aura/cell_a/#", 1);
  sub.start();
  REQUIRE(connected_within(sub));
  Client pub(options(broker.tls_port(), trusting(pki.ca.ca_file())), {});
  pub.start();
  REQUIRE(connected_within(pub));
  for (int i = 0; i < 200 && !inbox.wait([](Inbox& b) { return !b.messages.empty(); }, 0.05); ++i)
    REQUIRE(pub.publish("aura/cell_a/evidence/hr", R"({"bpm": 70})", 1, false));
  REQUIRE_FALSE(inbox.messages.empty());
  CHECK(inbox.messages.front().topic == "aura/cell_a/evidence/hr");
  CHECK(inbox.messages.front().payload == R"({"bpm": 70})");
}

TEST_CASE("mqtt tls: a broker certificate from another CA is refused, and the reason says so") {
  Pki pki;
  MosquittoBroker broker(users(), "", pki.broker_tls());
  SECTION("another CA file") {
    Inbox inbox;
    Client c(options(broker.tls_port(), trusting(pki.other.ca_file())), {}, inbox.on_connection());
    c.start();
    const std::string reason = inbox.refusal();
    CHECK_THAT(reason, Catch::StartsWith("TLS") && Catch::Contains("certificate verify failed"));
    CHECK_FALSE(inbox.ever_connected());
    CHECK_FALSE(c.connected());
    CHECK_THAT(c.last_error(), Catch::Contains("certificate verify failed"));
  }
  SECTION("no CA file: the system's CAs, which do not know the test's CA") {
    Inbox inbox;
    Client c(options(broker.tls_port(), Tls{}), {}, inbox.on_connection());
    c.start();
    CHECK_THAT(inbox.refusal(), Catch::Contains("certificate verify failed"));
    CHECK_FALSE(inbox.ever_connected());
  }
}

TEST_CASE("mqtt tls: a plain client on the TLS port never connects") {
  Pki pki;
  MosquittoBroker broker(users(), "", pki.broker_tls());
  Inbox inbox;
  Client plain(options(broker.tls_port(), std::nullopt), {}, inbox.on_connection());
  plain.start();
  CHECK_THAT(inbox.refusal(), Catch::Contains("connection lost"));
  std::this_thread::sleep_for(std::chrono::seconds(2));  // and not after a retry either
  CHECK_FALSE(inbox.ever_connected());
  CHECK_FALSE(plain.connected());
  // The broker's plain listener still takes it, so the refusal was the TLS port's.
  Client beside(options(broker.port(), std::nullopt), {});
  beside.start();
  CHECK(connected_within(beside));
}

TEST_CASE("mqtt tls: the broker's certificate must name the host, unless insecure") {
  Pki pki;
  const auto misnamed = pki.ca.issue("elsewhere", true, "DNS:elsewhere.example");
  MosquittoBroker broker(users(), "", BrokerTls{pki.ca.ca_file(), misnamed.cert_file, misnamed.key_file});
  Inbox strict_inbox;
  Client strict(options(broker.tls_port(), trusting(pki.ca.ca_file())), {}, strict_inbox.on_connection());
  strict.start();
  CHECK_THAT(strict_inbox.refusal(), Catch::StartsWith("TLS") && Catch::Contains("host name verification failed"));
  CHECK_FALSE(strict_inbox.ever_connected());
  Client insecure(options(broker.tls_port(), Tls{pki.ca.ca_file().string(), "", "", true}), {});
  insecure.start();
  CHECK(connected_within(insecure));
}

TEST_CASE("mqtt tls: with require_certificate only a client with the CA's certificate connects") {
  Pki pki;
  MosquittoBroker broker(users(), "", pki.broker_tls(true));
  Inbox without_inbox;
  Client without(options(broker.tls_port(), trusting(pki.ca.ca_file())), {}, without_inbox.on_connection());
  without.start();
  // The broker's alert ("tlsv13 alert certificate required"), or libmosquitto's "Protocol
  // error" when the alert is not read before the socket closes: a refusal either way.
  CHECK_FALSE(without_inbox.refusal().empty());
  CHECK_FALSE(without_inbox.ever_connected());
  Inbox with_inbox;
  Client with(options(broker.tls_port(), Tls{pki.ca.ca_file().string(), pki.client.cert_file.string(),
                                             pki.client.key_file.string()}),
              with_inbox.on_message());
  with.subscribe("aura/cell_a/status", 1);
  with.start();
  REQUIRE(connected_within(with));
  for (int i = 0; i < 200 && !with_inbox.wait([](Inbox& b) { return !b.messages.empty(); }, 0.05); ++i)
    REQUIRE(with.publish("aura/cell_a/status", "online", 1, false));
  CHECK_FALSE(with_inbox.messages.empty());
  // A certificate from another CA is no better than none.
  const auto stranger = pki.other.issue("stranger", false);
  Inbox stranger_inbox;
  Client strange(options(broker.tls_port(), Tls{pki.ca.ca_file().string(), stranger.cert_file.string(),
                                                stranger.key_file.string()}),
                 {}, stranger_inbox.on_connection());
  strange.start();
  CHECK_FALSE(stranger_inbox.refusal().empty());
  CHECK_FALSE(stranger_inbox.ever_connected());
}

TEST_CASE("mqtt tls: unusable files are errors naming the field and the file") {
  Pki pki;
  const std::string missing = (pki.dir.path() / "no-such-ca.pem").string();
  CHECK_THROWS_WITH(Client(options(1883, trusting(missing)), {}),
                    Catch::Contains("tls.ca_file") && Catch::Contains(missing) &&
                        Catch::Contains("No such file or directory"));
  const std::string text = (pki.dir.path() / "notes.txt").string();
  std::ofstream(text) << "not a certificate\n";
  CHECK_THROWS_WITH(Client(options(1883, trusting(text)), {}), Catch::Contains("tls.ca_file") && Catch::Contains(text) &&
                                                               Catch::Contains("no PEM certificate"));
  const std::string ca = pki.ca.ca_file().string(), cert = pki.client.cert_file.string();
  CHECK_THROWS_WITH(Client(options(1883, Tls{ca, cert, ""}), {}),
                    Catch::Contains("tls.key_file") && Catch::Contains(cert));
  CHECK_THROWS_WITH(Client(options(1883, Tls{ca, text, pki.client.key_file.string()}), {}),
                    Catch::Contains("tls.cert_file") && Catch::Contains(text));
  // The server's key with the client's certificate.
  const auto wrong_key = aura::mqtt::check_tls(Tls{ca, cert, pki.server.key_file.string()});
  REQUIRE(wrong_key);
  CHECK(wrong_key->field == "key_file");
  CHECK_THAT(wrong_key->message, Catch::Contains("is not the key of") && Catch::Contains(cert));
  CHECK_FALSE(aura::mqtt::check_tls(Tls{ca, cert, pki.client.key_file.string()}));
}

TEST_CASE("mqtt monitor config: tls files resolve against the task folder, errors name the field") {
  Pki pki;
  const auto task = pki.dir.path();  // the CA is at <task>/aura/aura-ca.pem
  using aura::mqtt_monitor::parse_config;
  const auto c = parse_config({{"cell", "cell_a"},
                               {"tls", {{"ca_file", "aura/aura-ca.pem"}, {"cert_file", "aura/cell_a.pem"},
                                        {"key_file", pki.client.key_file.string()}, {"insecure", true}}}},
                              task);
  REQUIRE(c.broker.tls);
  CHECK(c.broker.tls->ca_file == pki.ca.ca_file().string());
  CHECK(c.broker.tls->cert_file == pki.client.cert_file.string());
  CHECK(c.broker.tls->key_file == pki.client.key_file.string());
  CHECK(c.broker.tls->insecure);
  CHECK_FALSE(parse_config({{"cell", "cell_a"}}, task).broker.tls);
  CHECK_FALSE(parse_config({{"cell", "cell_a"}, {"tls", nlohmann::json::object()}}, task).broker.tls->insecure);
  CHECK_THROWS_WITH(parse_config({{"cell", "cell_a"}, {"tls", {{"ca_file", "certs/ca.pem"}}}}, task),
                    Catch::Contains("config /tls/ca_file") && Catch::Contains((task / "certs/ca.pem").string()));
  CHECK_THROWS_WITH(parse_config({{"cell", "cell_a"}, {"tls", {{"ca_file", "aura/aura-ca.pem"},
                                                                {"key_file", "aura/cell_a.key"}}}},
                                 task),
                    Catch::StartsWith("config /tls/cert_file"));
}
