// aura/api/server.hpp -- the HTTP server of the REST API and dashboard (Boost.Beast).
//
// The server owns an io_context and its thread(s); nothing it does runs on the cycle's
// thread. It binds in the constructor (an address in use is a std::runtime_error naming
// it) and stops in the destructor. HTTP/1.1 with keep-alive; each request is bounded
// (header and body limits: 431 / 413) and each connection has an idle timeout. A queued
// command is awaited on a timer, never by blocking an I/O thread. GET /api/events is a
// Server-Sent Events stream of Api::stream_update() (event "update", at most every
// stream_period, only when it changed; a comment line as keep-alive).
//
// Hardening (docs/api.md, "Security model"): the Host header must name this server (DNS
// rebinding); connections are limited in total and per client address, event streams in
// total and per client; a connection over a limit still gets one request read within
// overflow_timeout, and an authenticated POST (a stop above all) is served on it, anything
// else gets 503, so a client that fills the server cannot lock the operator out. Accept
// failures (descriptors exhausted) back off (AcceptBackoff) and are logged once.
// What it serves is a Service: an Api (aura-host), or another read-only one (aura-site).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "aura/api/api.hpp"

namespace aura::api {

struct ServerOptions {
  std::string address = "127.0.0.1";  // loopback unless told otherwise
  std::uint16_t port = 8080;          // 0: any free port (see Server::port())
  std::size_t max_header_bytes = 8 * 1024;
  std::size_t max_body_bytes = 16 * 1024;
  std::chrono::milliseconds idle_timeout{30000};
  std::chrono::milliseconds command_timeout{5000};  // the cycle must take a command by then
  std::chrono::milliseconds stream_period{200};
  std::size_t max_connections = 64;             // beyond this a connection is over the limit
  std::size_t max_connections_per_client = 32;  // per source address, likewise
  std::size_t max_streams = 16;                 // GET /api/events streams open at once (503 beyond)
  std::size_t max_streams_per_client = 8;       // per source address
  // Connections over a limit being read for an authenticated POST; one more closes the
  // oldest of them. Each must send its request within overflow_timeout.
  std::size_t overflow_slots = 16;
  std::chrono::milliseconds overflow_timeout{2000};
  // Host names accepted beside the bound address, localhost, 127.0.0.1 and [::1] (each
  // with the port; without it too on port 80), e.g. "robot-cell.local". Case-insensitive.
  std::vector<std::string> allowed_hosts;
  std::chrono::milliseconds accept_backoff_first{50};  // after a failed accept (EMFILE, ...)
  std::chrono::milliseconds accept_backoff_max{1000};
  unsigned threads = 1;
  std::string name = "aura-host";  // the Server header of every answer
};

// What a Server answers, called on its I/O threads (so thread-safe). handle is required.
struct Service {
  std::function<std::variant<Reply, PendingCommand>(const Request&)> handle;
  // Whether an Authorization header is a writer's: an over-limit connection still gets its
  // POST served. Empty: no one's, an over-limit connection gets 503 for every request.
  std::function<bool(std::string_view authorization)> authorized;
  // GET /api/events as Server-Sent Events of stream_update(), opened when read_authorized
  // says so (both or neither). Empty: no stream; /api/events goes to handle like any path.
  std::function<std::string()> stream_update;
  std::function<bool(const Request&)> read_authorized;
};

// The Service of an Api (`api` outlives it).
Service api_service(Api& api);

// The acceptor's policy after a failed accept (descriptors exhausted: EMFILE, ENFILE): wait
// `first`, doubling up to `max`, and log only the first failure of an episode.
// THREAD: not thread-safe; the server uses it from its accept chain only.
class AcceptBackoff {
 public:
  AcceptBackoff(std::chrono::milliseconds first, std::chrono::milliseconds max) : first_(first), max_(max) {}
  struct Step {
    std::chrono::milliseconds delay;  // before the next accept
    bool log;                         // the first failure of this episode
  };
  Step failed();
  // An accept succeeded: how many failures the episode it ends had (0: there was none).
  std::uint64_t succeeded();

 private:
  std::chrono::milliseconds first_, max_, next_{0};
  std::uint64_t failures_ = 0;
};

// "HOST:PORT", ":PORT" or "PORT" (then 127.0.0.1). Throws std::invalid_argument naming
// `flag`, what was found and what is expected.
std::pair<std::string, std::uint16_t> parse_listen_address(const std::string& spec, std::string_view flag = "--http");

// A fresh random bearer token (32 hex digits from std::random_device).
std::string generate_token();

class Server {
 public:
  Server(Api& api, ServerOptions options) : Server(api_service(api), std::move(options)) {}
  // Throws std::invalid_argument when service.handle is empty or only one of
  // stream_update / read_authorized is set.
  Server(Service service, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;  // the bound port
  std::string url() const;     // http://ADDRESS:PORT/

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::api
