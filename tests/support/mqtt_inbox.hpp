// What an aura::mqtt::Client receives and its connection events, for the MQTT tests: the
// handlers to give the client, and waits on what has come. The handlers run on the
// client's network thread; wait() calls `pred(*this)` with the lock held, so a predicate
// reads the fields directly (has_payload too); refusal() and ever_connected() lock.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

#include "aura/mqtt/client.hpp"

namespace aura::test {

struct MqttInbox {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<aura::mqtt::Message> messages;
  std::vector<aura::mqtt::ConnectionEvent> events;

  aura::mqtt::Client::MessageHandler on_message() {
    return [this](const aura::mqtt::Message& m) {
      std::lock_guard lock(mutex);
      messages.push_back(m);
      changed.notify_all();
    };
  }
  aura::mqtt::Client::ConnectionHandler on_connection() {
    return [this](const aura::mqtt::ConnectionEvent& e) {
      std::lock_guard lock(mutex);
      events.push_back(e);
      changed.notify_all();
    };
  }
  // Whether `pred` held within `seconds`.
  template <class Pred>
  bool wait(Pred pred, double seconds = 20.0) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return pred(*this); });
  }
  // Within a wait's predicate (the lock held).
  bool has_payload(const std::string& payload) const {
    for (const auto& m : messages)
      if (m.payload == payload) return true;
    return false;
  }
  // The first refusal's reason, or "" when none came within `seconds`.
  std::string refusal(double seconds = 20.0) {
    const auto refused = [](MqttInbox& b) {
      for (const auto& e : b.events)
        if (!e.connected) return true;
      return false;
    };
    if (!wait(refused, seconds)) return "";
    std::lock_guard lock(mutex);
    for (const auto& e : events)
      if (!e.connected) return e.reason;
    return "";
  }
  bool ever_connected() {
    std::lock_guard lock(mutex);
    for (const auto& e : events)
      if (e.connected) return true;
    return false;
  }
};

}  // namespace aura::test
