// aura/api/server.hpp -- the HTTP server of the REST API and dashboard (Boost.Beast).
//
// The server owns an io_context and its thread(s); nothing it does runs on the cycle's
// thread. It binds in the constructor (an address in use is a std::runtime_error naming
// it) and stops in the destructor. HTTP/1.1 with keep-alive; each request is bounded
// (header and body limits: 431 / 413) and each connection has an idle timeout. A queued
// command is awaited on a timer, never by blocking an I/O thread. GET /api/events is a
// Server-Sent Events stream of Api::stream_update() (event "update", at most every
// stream_period, only when it changed; a comment line as keep-alive).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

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
  std::size_t max_connections = 64;  // beyond this a new connection gets 503 and is closed
  unsigned threads = 1;
};

// "HOST:PORT", ":PORT" or "PORT" (then 127.0.0.1). Throws std::invalid_argument saying
// what was found and what is expected.
std::pair<std::string, std::uint16_t> parse_listen_address(const std::string& spec);

// A fresh random bearer token (32 hex digits from std::random_device).
std::string generate_token();

class Server {
 public:
  Server(Api& api, ServerOptions options);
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
