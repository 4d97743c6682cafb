#include "aura/mqtt/client.hpp"

#include <mosquitto.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace aura::mqtt {

namespace {

// mosquitto_lib_init once per process; cleanup is left to exit (other clients may live).
void init_library() {
  static const int rc = mosquitto_lib_init();
  if (rc != MOSQ_ERR_SUCCESS) throw std::runtime_error(std::string("mqtt: mosquitto_lib_init: ") + mosquitto_strerror(rc));
}

std::string error_text(int rc) {
  if (rc == MOSQ_ERR_ERRNO) return std::strerror(errno);
  return mosquitto_strerror(rc);
}

void check(int rc, const std::string& what) {
  if (rc != MOSQ_ERR_SUCCESS) throw std::runtime_error("mqtt: " + what + ": " + error_text(rc));
}

}  // namespace

Client::Client(ClientOptions options, MessageHandler on_message, ConnectionHandler on_connection)
    : options_(std::move(options)), on_message_(std::move(on_message)), on_connection_(std::move(on_connection)) {
  if (options_.host.empty()) throw std::runtime_error("mqtt: broker host is empty");
  if (options_.port < 1 || options_.port > 65535)
    throw std::runtime_error("mqtt: broker port " + std::to_string(options_.port) + " is not in 1..65535");
  init_library();
  handle_ = mosquitto_new(options_.client_id.empty() ? nullptr : options_.client_id.c_str(), true, this);
  if (handle_ == nullptr) throw std::runtime_error(std::string("mqtt: mosquitto_new: ") + std::strerror(errno));
  try {
    if (!options_.username.empty())
      check(mosquitto_username_pw_set(handle_, options_.username.c_str(),
                                      options_.password.empty() ? nullptr : options_.password.c_str()),
            "credentials");
    if (options_.will) {
      const Will& w = *options_.will;
      check(mosquitto_will_set(handle_, w.topic.c_str(), static_cast<int>(w.payload.size()), w.payload.data(), w.qos,
                               w.retain),
            "last will on '" + w.topic + "'");
    }
    check(mosquitto_reconnect_delay_set(handle_, static_cast<unsigned>(options_.reconnect_min_s),
                                        static_cast<unsigned>(options_.reconnect_max_s), true),
          "reconnect delay");
  } catch (...) {
    mosquitto_destroy(handle_);
    throw;
  }
  mosquitto_connect_callback_set(handle_, &Client::on_connect);
  mosquitto_disconnect_callback_set(handle_, &Client::on_disconnect);
  mosquitto_message_callback_set(handle_, &Client::on_message);
}

Client::~Client() {
  bool started = false;
  {
    std::lock_guard lock(mutex_);
    started = started_;
  }
  if (started) {
    mosquitto_disconnect(handle_);
    mosquitto_loop_stop(handle_, false);
  }
  mosquitto_destroy(handle_);
}

void Client::start() {
  {
    std::lock_guard lock(mutex_);
    if (started_) return;
    started_ = true;
  }
  // A broker that is not up yet is not an error: the network thread keeps retrying.
  const int rc = mosquitto_connect_async(handle_, options_.host.c_str(), options_.port, options_.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS) set_state(false, "connect to " + options_.host + ":" + std::to_string(options_.port) +
                                                   ": " + error_text(rc));
  check(mosquitto_loop_start(handle_), "network thread");
}

std::string Client::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

void Client::subscribe(const std::string& topic_filter, int qos) {
  {
    std::lock_guard lock(mutex_);
    subscriptions_.emplace_back(topic_filter, qos);
  }
  if (connected_.load()) {
    const int rc = mosquitto_subscribe(handle_, nullptr, topic_filter.c_str(), qos);
    if (rc != MOSQ_ERR_SUCCESS) set_state(connected_.load(), "subscribe '" + topic_filter + "': " + error_text(rc));
  }
}

bool Client::publish(const std::string& topic, const std::string& payload, int qos, bool retain) {
  if (!connected_.load()) {
    std::lock_guard lock(mutex_);
    last_error_ = "not connected to " + options_.host + ":" + std::to_string(options_.port);
    return false;
  }
  const int rc =
      mosquitto_publish(handle_, nullptr, topic.c_str(), static_cast<int>(payload.size()), payload.data(), qos, retain);
  if (rc == MOSQ_ERR_SUCCESS) return true;
  std::lock_guard lock(mutex_);
  last_error_ = "publish '" + topic + "': " + error_text(rc);
  return false;
}

void Client::set_state(bool connected, const std::string& reason) {
  connected_.store(connected);
  {
    std::lock_guard lock(mutex_);
    if (!reason.empty()) last_error_ = reason;
  }
  if (on_connection_) on_connection_(ConnectionEvent{connected, reason});
}

void Client::on_connect(mosquitto* handle, void* self, int rc) {
  auto* client = static_cast<Client*>(self);
  if (rc != 0) {
    client->set_state(false, mosquitto_connack_string(rc));
    return;
  }
  std::vector<std::pair<std::string, int>> subscriptions;
  {
    std::lock_guard lock(client->mutex_);
    subscriptions = client->subscriptions_;
  }
  for (const auto& [filter, qos] : subscriptions) {
    const int s = mosquitto_subscribe(handle, nullptr, filter.c_str(), qos);
    if (s != MOSQ_ERR_SUCCESS) spdlog::warn("mqtt: subscribe '{}': {}", filter, error_text(s));
  }
  client->set_state(true, "");
}

void Client::on_disconnect(mosquitto*, void* self, int rc) {
  auto* client = static_cast<Client*>(self);
  // rc 0: we asked for it (the destructor); anything else: the connection was lost.
  client->set_state(false, rc == 0 ? "disconnected" : "connection lost: " + error_text(rc));
}

void Client::on_message(mosquitto*, void* self, const mosquitto_message* message) {
  auto* client = static_cast<Client*>(self);
  if (!client->on_message_ || message == nullptr) return;
  Message m;
  m.topic = message->topic != nullptr ? message->topic : "";
  if (message->payload != nullptr && message->payloadlen > 0)
    m.payload.assign(static_cast<const char*>(message->payload), static_cast<std::size_t>(message->payloadlen));
  m.qos = message->qos;
  m.retain = message->retain;
  client->on_message_(m);
}

bool topic_matches(const std::string& filter, const std::string& topic) {
  bool result = false;
  return mosquitto_topic_matches_sub(filter.c_str(), topic.c_str(), &result) == MOSQ_ERR_SUCCESS && result;
}

}  // namespace aura::mqtt
