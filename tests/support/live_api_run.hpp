// One live run of a task with its REST API on a loopback port, for the API tests: the
// runtime runs on its own thread and marks the API ended when the run ends; end_run() (or
// the destructor) stops it. api_request() is a blocking one-shot HTTP client for it.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "aura/api/server.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"

namespace aura::test {

// A copy of the task folder `from` in `to` without its recorded episodes, for a run that
// writes into its task (teach-in); returns `to`.
inline std::filesystem::path copy_task_dir(const std::filesystem::path& from, const std::filesystem::path& to) {
  for (const auto& entry : std::filesystem::directory_iterator(from))
    if (entry.path().filename() != "episodes")
      std::filesystem::copy(entry.path(), to / entry.path().filename(), std::filesystem::copy_options::recursive);
  return to;
}

struct LiveApiRun {
  // `task_dir` loaded with `overrides` (--set style), run live from `source`; the API takes
  // `token`; the server listens on a free loopback port with `server_options`.
  LiveApiRun(const std::string& task_dir, std::vector<std::string> overrides, const std::string& source,
             const std::string& token, aura::api::ServerOptions server_options = {})
      : task(aura::task::load_task(task_dir, {"", std::move(overrides)})),
        registry(aura::plugin::SearchPath::standard(task.dir, {AURA_BINARY_DIR "/lib/aura/plugins"}, "", {})) {
    aura::runtime::RunOptions options;
    options.stop = &stop;
    options.source = source;
    options.clock = aura::runtime::ClockMode::live;
    runtime = std::make_unique<aura::runtime::Runtime>(task, options, registry);
    api = std::make_unique<aura::api::Api>(
        aura::api::RunSources{runtime->control(), runtime->world(), task, runtime->source_info()}, token);
    server_options.port = 0;
    server = std::make_unique<aura::api::Server>(*api, server_options);
    cycle = std::thread([this] {
      result = runtime->run();
      api->mark_ended(result.stopped_by, result.error);
    });
  }
  LiveApiRun(const LiveApiRun&) = delete;
  LiveApiRun& operator=(const LiveApiRun&) = delete;
  ~LiveApiRun() { end_run(); }

  void end_run() {
    if (!cycle.joinable()) return;
    stop.request();
    cycle.join();
  }

  aura::task::Task task;
  aura::plugin::Registry registry;
  aura::runtime::StopRequest stop;
  std::unique_ptr<aura::runtime::Runtime> runtime;
  std::unique_ptr<aura::api::Api> api;
  std::unique_ptr<aura::api::Server> server;
  std::thread cycle;
  aura::runtime::RunResult result;
};

struct ApiAnswer {
  unsigned status = 0;
  std::string body;
  nlohmann::json body_json() const { return nlohmann::json::parse(body); }
  // The error's code, or an ok answer's "code".
  std::string code() const {
    const nlohmann::json j = body_json();
    return j.contains("error") ? j["error"]["code"].get<std::string>() : j["code"].get<std::string>();
  }
  // The error's message, or an ok answer's "message".
  std::string message() const {
    const nlohmann::json j = body_json();
    return j.contains("error") ? j["error"]["message"].get<std::string>() : j["message"].get<std::string>();
  }
};

// One request on a fresh connection to the server on `port`, with the bearer `token`
// (none when empty) and a JSON `body` (none when empty).
inline ApiAnswer api_request(std::uint16_t port, boost::beast::http::verb method, const std::string& target,
                             const std::string& body, const std::string& token) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req(method, target, 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
  if (!body.empty()) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  return {res.result_int(), res.body()};
}

// Polls GET `target` every 20 ms until `ready(answer)` holds or `limit` has passed, and
// returns the last answer either way (the caller checks `ready` on it once more).
template <class Ready>
nlohmann::json poll_json(std::uint16_t port, const std::string& target, const std::string& token, Ready ready,
                         std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  nlohmann::json last;
  while (std::chrono::steady_clock::now() < deadline) {
    last = api_request(port, boost::beast::http::verb::get, target, "", token).body_json();
    if (ready(last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return last;
}

}  // namespace aura::test
