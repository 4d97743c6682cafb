// The MQTT client (aura/mqtt/client.hpp) against a real Mosquitto broker the test starts
// (tests/support/mosquitto_broker.hpp): publish/subscribe with QoS 1 and retain; a wrong
// password is refused with the broker's reason and never connects; a publish outside the
// user's ACL never reaches a subscriber, nor does a subscription outside it get anything;
// a killed broker is seen as a lost connection, and after its restart the client is back
// with its subscription renewed; the last will is published when a client dies.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "aura/mqtt/client.hpp"
#include "mosquitto_broker.hpp"
#include "mqtt_inbox.hpp"

using aura::mqtt::Client;
using aura::mqtt::ClientOptions;
using aura::mqtt::Message;
using aura::test::BrokerUser;
using aura::test::MosquittoBroker;

namespace {

using Inbox = aura::test::MqttInbox;

ClientOptions options(int port, const std::string& user, const std::string& password) {
  ClientOptions o;
  o.port = port;
  o.username = user;
  o.password = password;
  o.reconnect_min_s = 1;
  o.reconnect_max_s = 1;
  return o;
}

std::vector<BrokerUser> users() {
  return {{"admin", "admin-secret", {"readwrite #"}},
          {"wearable", "hr-secret", {"write aura/cell_a/evidence/#", "read aura/cell_a/status"}}};
}

bool connected_within(Client& c, double seconds = 20.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!c.connected()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace

TEST_CASE("mqtt client: publish and subscribe through an authenticating broker") {
  MosquittoBroker broker(users());
  Inbox inbox;
  Client sub(options(broker.port(), "admin", "admin-secret"), inbox.on_message(), inbox.on_connection());
  sub.subscribe("aura/+/evidence/#", 1);
  sub.start();
  REQUIRE(connected_within(sub));
  Client pub(options(broker.port(), "wearable", "hr-secret"), {});
  pub.start();
  REQUIRE(connected_within(pub));

  // The subscription takes effect asynchronously: publish until one arrives.
  for (int i = 0; i < 200 && !inbox.wait([](Inbox& b) { return !b.messages.empty(); }, 0.05); ++i)
    REQUIRE(pub.publish("aura/cell_a/evidence/hr", R"({"n": 1})", 1, false));
  REQUIRE(inbox.has_payload(R"({"n": 1})"));
  CHECK(inbox.messages.front().topic == "aura/cell_a/evidence/hr");
  CHECK(inbox.messages.front().qos == 1);
  CHECK(aura::mqtt::topic_matches("aura/+/evidence/#", "aura/cell_b/evidence/vlm"));
  CHECK_FALSE(aura::mqtt::topic_matches("aura/+/evidence/#", "aura/cell_b/status"));
}

TEST_CASE("mqtt client: a wrong password is refused and never connects") {
  MosquittoBroker broker(users());
  Inbox inbox;
  Client c(options(broker.port(), "wearable", "wrong"), {}, inbox.on_connection());
  c.start();
  REQUIRE(inbox.wait([](Inbox& b) { return !b.events.empty(); }));
  CHECK_FALSE(inbox.events.front().connected);
  CHECK_THAT(inbox.events.front().reason, Catch::Contains("not authorised"));
  CHECK_FALSE(c.connected());
  CHECK_FALSE(c.publish("aura/cell_a/evidence/hr", "{}", 1, false));
  CHECK_THAT(c.last_error(), Catch::Contains("not"));
}

TEST_CASE("mqtt client: the broker's ACL drops a publish and a subscription outside it") {
  MosquittoBroker broker(users());
  Inbox admin_inbox;
  Client admin(options(broker.port(), "admin", "admin-secret"), admin_inbox.on_message());
  admin.subscribe("aura/#", 1);
  admin.start();
  REQUIRE(connected_within(admin));
  Inbox wearable_inbox;
  Client wearable(options(broker.port(), "wearable", "hr-secret"), wearable_inbox.on_message());
  wearable.subscribe("aura/cell_b/#", 1);  // outside its read rights: the broker grants nothing
  wearable.start();
  REQUIRE(connected_within(wearable));

  // Denied first, then allowed, on one connection with QoS 1: the broker handles them in
  // order, so once the allowed message is in, the denied one would have been too.
  for (int i = 0; i < 200 && !admin_inbox.wait([](Inbox& b) { return b.has_payload("allowed"); }, 0.05); ++i) {
    REQUIRE(wearable.publish("aura/cell_b/evidence/hr", "denied", 1, false));
    REQUIRE(wearable.publish("aura/cell_a/evidence/hr", "allowed", 1, false));
  }
  REQUIRE(admin_inbox.has_payload("allowed"));
  CHECK_FALSE(admin_inbox.has_payload("denied"));
  // The admin publishes on cell_b, where the wearable subscribed without the right to read,
  // then on cell_a/status, which it may read; only the second reaches it.
  Client reader(options(broker.port(), "wearable", "hr-secret"), wearable_inbox.on_message());
  reader.subscribe("aura/cell_a/status", 1);
  reader.start();
  REQUIRE(connected_within(reader));
  for (int i = 0; i < 200 && !wearable_inbox.wait([](Inbox& b) { return b.has_payload("status"); }, 0.05); ++i) {
    REQUIRE(admin.publish("aura/cell_b/evidence/hr", "cell_b", 1, false));
    REQUIRE(admin.publish("aura/cell_a/status", "status", 1, false));
  }
  REQUIRE(wearable_inbox.has_payload("status"));
  CHECK_FALSE(wearable_inbox.has_payload("cell_b"));
}

TEST_CASE("mqtt client: a killed broker is a lost connection, and the client comes back") {
  MosquittoBroker broker(users());
  Inbox inbox;
  Client sub(options(broker.port(), "admin", "admin-secret"), inbox.on_message(), inbox.on_connection());
  sub.subscribe("aura/cell_a/#", 1);
  sub.start();
  REQUIRE(connected_within(sub));
  broker.kill();
  REQUIRE(inbox.wait([](Inbox& b) { return !b.events.empty() && !b.events.back().connected; }));
  CHECK_THAT(inbox.events.back().reason, Catch::Contains("lost"));
  CHECK_FALSE(sub.connected());
  broker.start();
  REQUIRE(connected_within(sub, 30.0));
  Client pub(options(broker.port(), "admin", "admin-secret"), {});
  pub.start();
  REQUIRE(connected_within(pub));
  // The subscription was renewed on the reconnect.
  for (int i = 0; i < 200 && !inbox.wait([](Inbox& b) { return b.has_payload("back"); }, 0.05); ++i)
    REQUIRE(pub.publish("aura/cell_a/evidence/x", "back", 1, false));
  CHECK(inbox.has_payload("back"));
}

TEST_CASE("mqtt client: the last will is published when a client dies") {
  MosquittoBroker broker(users());
  Inbox inbox;
  Client watcher(options(broker.port(), "admin", "admin-secret"), inbox.on_message());
  watcher.subscribe("aura/cell_a/status", 1);
  watcher.start();
  REQUIRE(connected_within(watcher));
  const pid_t child = ::fork();
  if (child == 0) {
    ClientOptions o = options(broker.port(), "admin", "admin-secret");
    o.will = aura::mqtt::Will{"aura/cell_a/status", "offline", 1, true};
    Client dying(o, {});
    dying.start();
    for (int i = 0; i < 2000 && !dying.connected(); ++i) ::usleep(10000);
    dying.publish("aura/cell_a/status", "online", 1, true);
    ::usleep(300000);
    ::_exit(dying.connected() ? 0 : 1);  // no disconnect: the broker sees the socket close
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  REQUIRE(inbox.wait([](Inbox& b) { return b.has_payload("offline"); }));
  CHECK(inbox.has_payload("online"));
}
