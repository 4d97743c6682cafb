#include "aura/mqtt/client.hpp"

#include <mosquitto.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509err.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <memory>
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

// A key's passphrase is never asked for (libmosquitto and OpenSSL would read the terminal).
int no_passphrase(char*, int, int, void*) { return 0; }

std::string openssl_reason() {
  const unsigned long code = ERR_peek_last_error();
  const char* reason = code != 0 ? ERR_reason_error_string(code) : nullptr;
  ERR_clear_error();
  return reason != nullptr ? std::string(" (") + reason + ")" : "";
}

std::optional<TlsProblem> unreadable(const std::string& field, const std::string& file) {
  if (file.empty() || std::ifstream(file).good()) return std::nullopt;
  return TlsProblem{field, "cannot read '" + file + "': " + std::strerror(errno)};
}

}  // namespace

std::optional<TlsProblem> check_tls(const Tls& tls) {
  if (!tls.cert_file.empty() && tls.key_file.empty())
    return TlsProblem{"key_file", "missing: cert_file '" + tls.cert_file + "' needs its private key"};
  if (tls.cert_file.empty() && !tls.key_file.empty())
    return TlsProblem{"cert_file", "missing: key_file '" + tls.key_file + "' needs its certificate"};
  for (const auto& [field, file] : {std::pair{"ca_file", &tls.ca_file}, std::pair{"cert_file", &tls.cert_file},
                                    std::pair{"key_file", &tls.key_file}})
    if (auto problem = unreadable(field, *file)) return problem;
  // Load them as the handshake will, so that a wrong file is an error now, not a broker
  // that is never reached.
  const std::unique_ptr<SSL_CTX, decltype(&SSL_CTX_free)> ctx(SSL_CTX_new(TLS_client_method()), &SSL_CTX_free);
  if (!ctx) return TlsProblem{"ca_file", "OpenSSL cannot make a context" + openssl_reason()};
  SSL_CTX_set_default_passwd_cb(ctx.get(), &no_passphrase);
  if (!tls.ca_file.empty() && SSL_CTX_load_verify_locations(ctx.get(), tls.ca_file.c_str(), nullptr) != 1)
    return TlsProblem{"ca_file", "'" + tls.ca_file + "' holds no PEM certificate" + openssl_reason()};
  if (tls.cert_file.empty()) return std::nullopt;
  if (SSL_CTX_use_certificate_chain_file(ctx.get(), tls.cert_file.c_str()) != 1)
    return TlsProblem{"cert_file", "'" + tls.cert_file + "' holds no PEM certificate" + openssl_reason()};
  if (SSL_CTX_use_PrivateKey_file(ctx.get(), tls.key_file.c_str(), SSL_FILETYPE_PEM) == 1) return std::nullopt;
  if (ERR_GET_REASON(ERR_peek_last_error()) == X509_R_KEY_VALUES_MISMATCH) {
    ERR_clear_error();
    return TlsProblem{"key_file", "'" + tls.key_file + "' is not the key of cert_file '" + tls.cert_file + "'"};
  }
  return TlsProblem{"key_file", "'" + tls.key_file + "' holds no unencrypted PEM private key" + openssl_reason()};
}

std::pair<std::string, int> parse_broker_address(const std::string& spec, const std::string& flag) {
  const auto colon = spec.rfind(':');
  std::string host = spec.substr(0, colon);
  if (host.empty())
    throw std::invalid_argument(flag + ": found \"" + spec + "\", expected HOST:PORT (e.g. 127.0.0.1:1883)");
  if (colon == std::string::npos) return {host, 1883};
  const std::string port = spec.substr(colon + 1);
  int value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value < 1 || value > 65535)
    throw std::invalid_argument(flag + ": found port \"" + port + "\" in \"" + spec + "\", expected 1..65535");
  return {host, value};
}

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
    if (options_.tls) set_tls();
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
  // OpenSSL's reasons reach us only through libmosquitto's log.
  if (options_.tls) mosquitto_log_callback_set(handle_, &Client::on_log);
}

void Client::set_tls() {
  const Tls& tls = *options_.tls;
  if (const auto problem = check_tls(tls)) throw std::runtime_error("mqtt: tls." + problem->field + ": " + problem->message);
  const auto file = [](const std::string& f) { return f.empty() ? nullptr : f.c_str(); };
  // Without a CA file: OpenSSL's folder of the system's CAs (/usr/lib/ssl/certs on Debian).
  check(mosquitto_tls_set(handle_, file(tls.ca_file), tls.ca_file.empty() ? X509_get_default_cert_dir() : nullptr,
                          file(tls.cert_file), file(tls.key_file), &no_passphrase),
        "tls files");
  // Verify the broker's certificate chain always; `insecure` only skips the host name.
  check(mosquitto_tls_opts_set(handle_, SSL_VERIFY_PEER, nullptr, nullptr), "tls options");
  check(mosquitto_tls_insecure_set(handle_, tls.insecure), "tls.insecure");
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
                                                   ": " + error_text(rc) + take_log_error());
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
    client->reported_log_error_.clear();
    client->log_error_.clear();
  }
  for (const auto& [filter, qos] : subscriptions) {
    const int s = mosquitto_subscribe(handle, nullptr, filter.c_str(), qos);
    if (s != MOSQ_ERR_SUCCESS) spdlog::warn("mqtt: subscribe '{}': {}", filter, error_text(s));
  }
  client->set_state(true, "");
}

void Client::on_disconnect(mosquitto*, void* self, int rc) {
  auto* client = static_cast<Client*>(self);
  // rc 0: we asked for it (the destructor); anything else: the connection was lost, or a
  // TLS session failed (libmosquitto logged OpenSSL's reason just before).
  if (rc == 0) client->set_state(false, "disconnected");
  else client->set_state(false, "connection lost: " + error_text(rc) + client->take_log_error());
}

std::string Client::take_log_error() {
  std::lock_guard lock(mutex_);
  std::string detail;
  detail.swap(log_error_);
  return detail.empty() ? "" : " (" + detail + ")";
}

void Client::on_log(mosquitto*, void* self, int level, const char* text) {
  if (level != MOSQ_LOG_ERR || text == nullptr) return;
  auto* client = static_cast<Client*>(self);
  const std::string line = text;
  spdlog::debug("mqtt {}:{}: {}", client->options_.host, client->options_.port, line);
  // OpenSSL's error queue comes as "OpenSSL Error[0]: ...", "[1]: ..."; the first is the cause.
  if (line.rfind("OpenSSL Error[", 0) == 0 && line.rfind("OpenSSL Error[0]", 0) != 0) return;
  {
    std::lock_guard lock(client->mutex_);
    client->log_error_ = line;
    // A failed TLS handshake, also on a reconnect attempt, which has no callback of its
    // own: reported once until the next connect, or a different reason.
    if (client->connected_.load() || line == client->reported_log_error_) return;
    client->reported_log_error_ = line;
  }
  // libmosquitto holds its log lock here; a handler cannot take it again through this
  // Client, since publish and subscribe do not call libmosquitto while disconnected.
  client->set_state(false, "TLS: " + line);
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
