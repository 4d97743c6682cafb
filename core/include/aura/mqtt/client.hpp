// aura/mqtt/client.hpp -- an RAII MQTT 3.1.1 client over libmosquitto.
//
// A Client connects to one broker (username/password, optional TLS, optional last will)
// and keeps itself connected: libmosquitto's network thread (mosquitto_loop_start) runs
// the connection and reconnects with a bounded exponential backoff after the broker goes
// away; every subscription made through subscribe() is renewed on each (re)connect.
// publish() queues a message (QoS 0/1/2, retained or not) and never blocks on the
// network. The destructor disconnects (the will is not sent then) and joins the thread.
//
// THREAD: every member may be called from any thread. The handlers run on the network
// thread, one at a time; they must not destroy the Client. Messages published while
// disconnected are refused (publish returns false), never queued for later.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

struct mosquitto;
struct mosquitto_message;

namespace aura::mqtt {

struct Will {
  std::string topic;
  std::string payload;
  int qos = 1;
  bool retain = true;
};

// TLS to the broker (a mosquitto listener with cafile/certfile/keyfile). The broker's
// certificate must chain to a CA in ca_file (empty: the system's trusted CAs) and, unless
// `insecure`, name `host`. cert_file and key_file (PEM, the key unencrypted) go together:
// the client certificate a listener with require_certificate asks for.
struct Tls {
  std::string ca_file;
  std::string cert_file;
  std::string key_file;
  bool insecure = false;  // true: no check that the broker's certificate names `host`
};

// What makes the files of `tls` unusable: the field ("ca_file", "cert_file" or
// "key_file") and why, naming the file (unreadable, no PEM certificate or key in it, an
// encrypted key, a key that does not match the certificate, one given without the other).
struct TlsProblem {
  std::string field;
  std::string message;
};
std::optional<TlsProblem> check_tls(const Tls& tls);

// A broker as the command lines take it: "HOST:PORT" or "HOST" (port 1883). Throws
// std::invalid_argument naming `flag`, what was found and what is expected.
std::pair<std::string, int> parse_broker_address(const std::string& spec, const std::string& flag);

struct ClientOptions {
  std::string host = "127.0.0.1";
  int port = 1883;
  std::string client_id;  // empty: the broker assigns one (clean session)
  std::string username;   // empty: no credentials
  std::string password;
  int keepalive_s = 5;
  std::optional<Will> will;
  std::optional<Tls> tls;  // nullopt: plain TCP
  int reconnect_min_s = 1;   // backoff after a lost connection, doubling up to the max
  int reconnect_max_s = 4;
};

struct Message {
  std::string topic;
  std::string payload;
  int qos = 0;
  bool retain = false;
};

// Why the connection changed: connected, or the broker's/socket's reason for not being.
struct ConnectionEvent {
  bool connected = false;
  // "" when connected; e.g. "Connection Refused: not authorised.", or for a failed TLS
  // handshake "TLS: OpenSSL Error[0]: error:0A000086:SSL routines::certificate verify failed".
  std::string reason;
};

class Client {
 public:
  using MessageHandler = std::function<void(const Message&)>;
  using ConnectionHandler = std::function<void(const ConnectionEvent&)>;

  // Throws std::runtime_error (with libmosquitto's reason) when the options are unusable
  // (empty host, port out of range, a will topic with wildcards, TLS files that
  // check_tls refuses: "mqtt: tls.ca_file: cannot read ..."). Does not connect yet.
  Client(ClientOptions options, MessageHandler on_message, ConnectionHandler on_connection = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Starts connecting in the background (the broker need not be up yet). Idempotent.
  void start();
  bool connected() const { return connected_.load(); }
  // The last reason the connection was refused or lost ("" when none).
  std::string last_error() const;

  // Subscribes now when connected, and again on every reconnect.
  void subscribe(const std::string& topic_filter, int qos);
  // Queues a message; false (with last_error) when not connected or refused.
  bool publish(const std::string& topic, const std::string& payload, int qos, bool retain);

  const ClientOptions& options() const { return options_; }

 private:
  static void on_connect(mosquitto*, void* self, int rc);
  static void on_disconnect(mosquitto*, void* self, int rc);
  static void on_message(mosquitto*, void* self, const mosquitto_message* message);
  static void on_log(mosquitto*, void* self, int level, const char* text);
  void set_tls();
  std::string take_log_error();  // " (<log_error_>)" or "", clearing it
  void set_state(bool connected, const std::string& reason);

  ClientOptions options_;
  MessageHandler on_message_;
  ConnectionHandler on_connection_;
  mosquitto* handle_ = nullptr;
  std::atomic<bool> connected_{false};
  bool started_ = false;
  mutable std::mutex mutex_;  // subscriptions_, last_error_, started_, the log errors
  std::vector<std::pair<std::string, int>> subscriptions_;
  std::string last_error_;
  std::string log_error_;           // libmosquitto's last error line (OpenSSL's reason), until reported
  std::string reported_log_error_;  // the last one on_log reported as an event, until connected
};

// Whether `topic` matches the MQTT filter `filter` ('+' one level, '#' the rest).
bool topic_matches(const std::string& filter, const std::string& topic);

}  // namespace aura::mqtt
