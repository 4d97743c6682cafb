// aura/api/host_http.hpp -- `aura-host --http ADDRESS`: the REST API and dashboard beside
// a run (a runtime::RunObserver).
#pragma once

#include <ostream>
#include <string>

#include "aura/api/server.hpp"
#include "aura/runtime/run_observer.hpp"
#include "aura/runtime/stop_request.hpp"

namespace aura::api {

struct HttpOptions {
  ServerOptions server;   // address and port from --http (parse_listen_address)
  std::string token_env;  // --http-token-env NAME: the token is that variable's value
  bool linger = false;    // --http-linger: keep serving after the run until `stop` is requested
  const runtime::StopRequest* stop = nullptr;  // the host's signals (aura/host/console.hpp); needed by linger
};

// The bearer token: the variable named by `token_env` (which must hold at least 16
// characters), or a fresh generate_token() when `token_env` is empty. Throws
// std::runtime_error naming the variable when it is unset or too short.
std::string resolve_token(const std::string& token_env);

// Starts the server when the run starts and prints, once, the dashboard URL and (when
// generated) the token to `out`. The server stops when the run's observer goes.
runtime::RunObserverFactory http_observer(HttpOptions options, std::ostream& out);

}  // namespace aura::api
