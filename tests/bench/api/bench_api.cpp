// The REST API under load while the loop runs live. Each case is one 3 s live run of
// tasks/hand_layup on a generated 320x240 pattern at 30 fps (perception off, bt-only engine,
// the prog executor), with N loopback clients sending GET /api/state back to back over
// keep-alive connections for the whole run. Reported per run:
//   state_req_per_s   requests answered per second of the run (all clients together)
//   cycles, cycle_ratio  cycles run, and that over the frames the source offered (a live
//                        run drops a frame it is more than a frame late for)
//   cycle_p50_us, cycle_p99_us  the runtime's own time per cycle (summary "timing.cycle_us")
#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "aura/api/api.hpp"
#include "aura/api/server.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

constexpr int kFps = 30;
constexpr int kSeconds = 3;
constexpr const char* kToken = "bench-token-0123456789";

// Sends GET /api/state until `stop`; returns the number of 200 answers.
std::uint64_t client(std::uint16_t port, const std::atomic<bool>& stop) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  beast::flat_buffer buffer;
  http::request<http::empty_body> req(http::verb::get, "/api/state", 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));  // the server checks Host
  req.set(http::field::authorization, std::string("Bearer ") + kToken);  // and reads need the token
  std::uint64_t ok = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    http::write(stream, req);
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    if (res.result_int() == 200 && !res.body().empty()) ++ok;
  }
  return ok;
}

void BM_LiveRunWithStateClients(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  const aura::task::Task task = aura::task::load_task(
      AURA_SOURCE_DIR "/tasks/hand_layup",
      {"", {"workflow_config.monitors.perception.enabled=false", "workflow_config.decision_engine.mode=bt-only"}});
  double requests_per_s = 0, cycles = 0, p50 = 0, p99 = 0;
  for (auto _ : state) {
    aura::plugin::Registry registry(aura::plugin::SearchPath::standard(task.dir, {AURA_BINARY_DIR "/lib/aura/plugins"}, "", {}));
    aura::runtime::RunOptions options;
    options.source = "pattern:320x240@" + std::to_string(kFps) + ":" + std::to_string(kSeconds);
    options.clock = aura::runtime::ClockMode::live;
    aura::runtime::Runtime runtime(task, options, registry);
    aura::api::Api api({runtime.control(), runtime.world(), task, runtime.source_info()}, kToken);
    aura::api::ServerOptions server_options;
    server_options.port = 0;
    aura::api::Server server(api, server_options);

    std::atomic<bool> stop{false};
    std::vector<std::uint64_t> answered(static_cast<std::size_t>(clients), 0);
    std::vector<std::thread> threads;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < clients; ++i)
      threads.emplace_back([&, i] { answered[static_cast<std::size_t>(i)] = client(server.port(), stop); });
    const auto result = runtime.run();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stop = true;
    for (auto& t : threads) t.join();
    std::uint64_t total = 0;
    for (auto n : answered) total += n;
    requests_per_s = static_cast<double>(total) / wall;
    cycles = static_cast<double>(result.cycles);
    p50 = result.summary["timing"]["cycle_us"]["p50"];
    p99 = result.summary["timing"]["cycle_us"]["p99"];
  }
  state.counters["state_req_per_s"] = requests_per_s;
  state.counters["cycles"] = cycles;
  state.counters["cycle_ratio"] = cycles / (kFps * kSeconds);
  state.counters["cycle_p50_us"] = p50;
  state.counters["cycle_p99_us"] = p99;
}
BENCHMARK(BM_LiveRunWithStateClients)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
