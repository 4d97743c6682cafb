// aura/site/site.hpp -- aura-site: a read-only dashboard of every cell on a broker.
//
// A Site subscribes <prefix>/+/status, <prefix>/+/decisions and <prefix>/+/snapshot (QoS
// 1) with one aura::mqtt::Client, which reconnects by itself and renews them, feeds what
// arrives into a CellBook, and serves over HTTP (aura::api::Server, so the same Host check
// and connection limits as aura-host's API):
//   GET /                 the page (core/src/site/page, embedded; it polls /api/cells)
//   GET /api/cells        {"prefix", "stale_after_s", "broker": {"host", "port",
//                          "connected", "last_error"}, "messages", "cells": [...]}
//   GET /api/cells/<cell> one cell (CellBook::cell_json), 404 not_found when unknown.
// Anything else is 404 (405 for a method other than GET); it publishes nothing and takes
// no commands. docs/distributed.md, "Site dashboard".
// THREAD: constructed and destroyed on one thread; the client's and the server's threads
// do the rest.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <utility>

#include "aura/api/server.hpp"
#include "aura/mqtt/client.hpp"
#include "aura/site/cell_book.hpp"

namespace aura::site {

struct SiteOptions {
  mqtt::ClientOptions broker;  // host, port, username, password
  CellBookOptions book;
  api::ServerOptions http;     // address, port, allowed_hosts
};

// --prefix: non-empty topic levels, no wildcard (+ #). Throws std::invalid_argument.
void check_prefix(const std::string& prefix);

class Site {
 public:
  // Binds the HTTP server (a std::runtime_error naming the address when it cannot) and
  // starts connecting to the broker, which need not be up yet.
  explicit Site(SiteOptions options);
  ~Site();
  Site(const Site&) = delete;
  Site& operator=(const Site&) = delete;

  std::string url() const { return server_->url(); }

 private:
  api::Reply handle(const api::Request& request) const;  // what the server calls
  api::Reply cells() const;
  api::Reply cell(const std::string& name) const;

  SiteOptions options_;
  CellBook book_;
  std::atomic<bool> stopping_{false};
  std::unique_ptr<mqtt::Client> client_;
  std::unique_ptr<api::Server> server_;
};

}  // namespace aura::site
