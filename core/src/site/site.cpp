#include "aura/site/site.hpp"

#include <charconv>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "aura/api/http_text.hpp"
#include "aura/site/assets.hpp"

namespace aura::site {

namespace {

using json = nlohmann::json;

constexpr const char* kLeaves[] = {"status", "decisions", "snapshot"};

api::Reply json_reply(const json& body) {
  api::Reply r;
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

}  // namespace

void check_prefix(const std::string& prefix) {
  if (prefix.empty() || prefix.front() == '/' || prefix.back() == '/' || prefix.find("//") != std::string::npos ||
      prefix.find_first_of("+#") != std::string::npos)
    throw std::invalid_argument("--prefix: found \"" + prefix +
                                "\", expected topic levels without wildcards, e.g. aura or site1/aura");
}

Site::Site(SiteOptions options) : options_(std::move(options)), book_(options_.book) {
  check_prefix(options_.book.prefix);
  const std::string broker = options_.broker.host + ":" + std::to_string(options_.broker.port);
  client_ = std::make_unique<mqtt::Client>(
      options_.broker, [this](const mqtt::Message& m) { book_.add(m, CellBook::Clock::now()); },
      [this, broker, last = std::string()](const mqtt::ConnectionEvent& e) mutable {
        if (stopping_) return;  // the destructor's own disconnect
        if (e.connected)
          spdlog::info("site: connected to {}, following {}/+/{{status,decisions,snapshot}}", broker,
                       options_.book.prefix);
        else if (e.reason != last)  // each retry fails alike: say it once per outage
          spdlog::warn("site: broker {}: {}; retrying", broker, e.reason);
        last = e.reason;
      });
  for (const char* leaf : kLeaves) client_->subscribe(options_.book.prefix + "/+/" + leaf, 1);
  api::ServerOptions http = options_.http;
  http.name = "aura-site";
  server_ = std::make_unique<api::Server>(api::Service{[this](const api::Request& r) { return handle(r); }, {}, {}, {}},
                                          std::move(http));
  client_->start();
}

Site::~Site() {
  server_.reset();
  stopping_ = true;
}

api::Reply Site::handle(const api::Request& request) const {
  const std::string_view path = request.target.substr(0, request.target.find('?'));
  if (request.method != "GET") {
    api::Reply r = api::error_reply(405, "method_not_allowed",
                                    "aura-site is read-only: " + std::string(request.method) + " " + std::string(path) +
                                        " is not served; use GET");
    r.headers.emplace_back("Allow", "GET");
    return r;
  }
  if (path == "/api/cells") return cells();
  constexpr std::string_view kCell = "/api/cells/";
  if (path.size() > kCell.size() && path.substr(0, kCell.size()) == kCell &&
      path.find('/', kCell.size()) == std::string_view::npos)
    return cell(api::percent_decode(path.substr(kCell.size())));
  if (path.substr(0, 5) != "/api/") {
    if (const Asset* asset = find_asset(path == "/" ? "/index.html" : path)) {
      api::Reply r;
      r.content_type = std::string(asset->content_type);
      r.body = std::string(asset->data);
      r.headers.emplace_back("Cache-Control", "no-cache");
      return r;
    }
  }
  return api::error_reply(404, "not_found",
                          "no endpoint " + std::string(path) + "; aura-site serves /, /api/cells and /api/cells/<cell>");
}

api::Reply Site::cells() const {
  const auto now = CellBook::Clock::now();
  return json_reply({{"prefix", options_.book.prefix},
                     {"stale_after_s", options_.book.stale_after_s},
                     {"broker",
                      {{"host", options_.broker.host},
                       {"port", options_.broker.port},
                       {"connected", client_->connected()},
                       {"last_error", client_->last_error()}}},
                     {"messages", book_.messages()},
                     {"cells", book_.cells_json(now)}});
}

api::Reply Site::cell(const std::string& name) const {
  if (auto found = book_.cell_json(name, CellBook::Clock::now())) return json_reply(*found);
  return api::error_reply(404, "not_found",
                          "no cell \"" + name + "\" has published under " + options_.book.prefix +
                              "/ (GET /api/cells lists them)");
}

}  // namespace aura::site
