#include "aura/api/host_http.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "aura/runtime/runtime.hpp"

namespace aura::api {

namespace {

constexpr std::size_t kMinTokenChars = 16;

bool is_loopback(const std::string& address) {
  return address.rfind("127.", 0) == 0 || address == "::1" || address == "localhost";
}

class HttpObserver : public runtime::RunObserver {
 public:
  HttpObserver(runtime::Runtime& runtime, const task::Task& task, const HttpOptions& options, std::ostream& out)
      : api_(RunSources{runtime.control(), runtime.world(), task, runtime.source_info()}, resolve_token(options.token_env)),
        server_(api_, options.server),
        linger_(options.linger),
        stop_(options.stop) {
    if (linger_ && !stop_) throw std::invalid_argument("--http-linger needs a stop request to wait for");
    if (!is_loopback(options.server.address))
      spdlog::warn("api: listening on {}, which other machines can reach; mutations still need the token",
                   options.server.address);
    out << "  api:       " << server_.url() << " (dashboard; GET /api/health)\n";
    if (options.token_env.empty()) {
      out << "  api token: " << api_.token() << "  (requests need \"Authorization: Bearer <token>\"; "
          << "dashboard: " << server_.url() << "#token=" << api_.token() << ")\n";
    } else {
      out << "  api token: from $" << options.token_env << "\n";
    }
    out.flush();
  }

  void run_ended(const runtime::RunResult& result) override {
    api_.mark_ended(result.stopped_by, result.error, result.ground_truth);
  }

  void before_exit() override {
    if (!linger_) return;
    spdlog::info("api: the run has ended; still serving {} until SIGINT/SIGTERM (--http-linger)", server_.url());
    while (!stop_->requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }

 private:
  Api api_;
  Server server_;
  bool linger_;
  const runtime::StopRequest* stop_;
};

}  // namespace

std::string resolve_token(const std::string& token_env) {
  if (token_env.empty()) return generate_token();
  const char* value = std::getenv(token_env.c_str());
  if (!value || !*value)
    throw std::runtime_error("--http-token-env " + token_env + ": the environment variable " + token_env +
                             " is not set or empty");
  const std::string token = value;
  if (token.size() < kMinTokenChars)
    throw std::runtime_error("--http-token-env " + token_env + ": the token has " + std::to_string(token.size()) +
                             " characters; at least " + std::to_string(kMinTokenChars) + " are required");
  return token;
}

runtime::RunObserverFactory http_observer(HttpOptions options, std::ostream& out) {
  return [options = std::move(options), &out](runtime::Runtime& runtime, const task::Task& task) {
    return std::make_unique<HttpObserver>(runtime, task, options, out);
  };
}

}  // namespace aura::api
