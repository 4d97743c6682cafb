// MQTT evidence -> world model on loopback (issue #22): a remote monitor publishes a
// hand-layup evidence patch (QoS 1) through a real Mosquitto broker (password + ACL, the
// test fixture); the mqtt monitor's path takes it on the client's network thread (the
// message parsed, clock offset and age checked by RemoteEvidence) and the world model
// applies it. Per message: publish -> applied, reported as median_us / p99_us counters.
// Not included: the runtime's cycle, which applies queued evidence once per loop tick
// (docs/performance.md). BM_PublishedDecisions4Cells: the decision rate 4 cells'
// --mqtt-publish sustain through one broker to one dashboard. Run:
//   build/<dir>/bin/bench_mqtt --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "aura/host/mqtt_publisher.hpp"
#include "aura/mqtt/client.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"
#include "aura/world/world_model.hpp"
#include "auraplug/mqtt/remote_evidence.hpp"
#include "mosquitto_broker.hpp"

using nlohmann::json;

namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

aura::mqtt::ClientOptions options(int port, const std::string& user, const std::string& password) {
  aura::mqtt::ClientOptions o;
  o.port = port;
  o.username = user;
  o.password = password;
  return o;
}

void wait_connected(const aura::mqtt::Client& c) {
  for (int i = 0; i < 2000 && !c.connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

void BM_MqttEvidenceToWorld(benchmark::State& state) {
  spdlog::set_level(spdlog::level::warn);
  aura::test::MosquittoBroker broker({{"cell", "cell-secret", {"read aura/+/evidence/#"}},
                                      {"vlm", "vlm-secret", {"write aura/cell_a/evidence/vlm"}}});
  aura::world::WorldModel world(
      aura::world::world_spec_from_task(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup")));
  aura::mqtt_monitor::RemoteEvidence remote(aura::mqtt_monitor::RemoteEvidenceConfig{2.0, 64, std::nullopt});
  std::mutex mutex;
  std::condition_variable applied_cv;
  std::uint64_t applied = 0;
  aura::mqtt::Client cell(options(broker.port(), "cell", "cell-secret"), [&](const aura::mqtt::Message& m) {
    std::lock_guard lock(mutex);
    auto verdict = remote.take(m.topic, m.payload, unix_now());
    if (!verdict.patch) return;
    aura::world::Evidence e;
    e.source = "remote";
    e.patch = std::move(*verdict.patch);
    const auto result = world.apply(e);
    if (result.applied) ++applied;
    applied_cv.notify_all();
  });
  cell.subscribe("aura/cell_a/evidence/+", 1);
  cell.start();
  aura::mqtt::Client vlm(options(broker.port(), "vlm", "vlm-secret"), {});
  vlm.start();
  wait_connected(cell);
  wait_connected(vlm);
  // The subscription is granted asynchronously: publish until the first one is applied.
  for (int i = 0; i < 1000; ++i) {
    vlm.publish("aura/cell_a/evidence/vlm", json{{"sent_unix_s", unix_now()}, {"state", {{"resin_added", true}}}}.dump(), 1,
                false);
    std::unique_lock lock(mutex);
    if (applied_cv.wait_for(lock, std::chrono::milliseconds(10), [&] { return applied > 0; })) break;
  }
  std::vector<double> latencies_us;
  int layers = 0;
  for (auto _ : state) {
    const json patch = {{"sent_unix_s", unix_now()},
                        {"state", {{"layers_placed", layers++ % 4}, {"current_action", "place_sheet_1"}}},
                        {"objects", {{"resin_bottle", {{"location", "workplace"}}}}},
                        {"confidence", 0.8}};
    const std::string text = patch.dump();
    std::unique_lock lock(mutex);
    const std::uint64_t before = applied;
    const auto start = std::chrono::steady_clock::now();
    lock.unlock();
    vlm.publish("aura/cell_a/evidence/vlm", text, 1, false);
    lock.lock();
    if (!applied_cv.wait_for(lock, std::chrono::seconds(5), [&] { return applied > before; })) {
      state.SkipWithError("evidence did not arrive within 5 s");
      break;
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    latencies_us.push_back(us);
    state.SetIterationTime(us / 1e6);
  }
  if (latencies_us.empty()) return;
  std::sort(latencies_us.begin(), latencies_us.end());
  state.counters["median_us"] = latencies_us[latencies_us.size() / 2];
  state.counters["p99_us"] = latencies_us[std::min(latencies_us.size() - 1, latencies_us.size() * 99 / 100)];
  state.counters["messages"] = static_cast<double>(latencies_us.size());
}
BENCHMARK(BM_MqttEvidenceToWorld)->UseManualTime()->Unit(benchmark::kMicrosecond)->Iterations(2000);

// Published decision rate: 4 cells' publishers (aura/host/mqtt_publisher.hpp, what
// aura-host --mqtt-publish runs) each hand it `per_cell` decisions.jsonl rows as fast as
// their cycle threads can; a dashboard subscribed to aura/+/decisions counts them. Time:
// first publish -> last decision received; decisions_per_s counts all 4 cells.
void BM_PublishedDecisions4Cells(benchmark::State& state) {
  spdlog::set_level(spdlog::level::warn);
  constexpr int kCells = 4;
  const int per_cell = static_cast<int>(state.range(0));
  std::vector<aura::test::BrokerUser> users{{"dashboard", "dash-secret", {"read aura/#"}}};
  for (int c = 0; c < kCells; ++c)
    users.push_back({"cell_" + std::to_string(c), "cell-secret", {"write aura/cell_" + std::to_string(c) + "/#"}});
  // The broker's default keeps at most 1,000 QoS 1 messages queued per subscriber and drops
  // the rest: a dashboard taking 10,000 decisions at once needs it unbounded (docs/distributed.md).
  aura::test::MosquittoBroker broker(users, "max_queued_messages 0\n");
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t received = 0;
  aura::mqtt::Client dashboard(options(broker.port(), "dashboard", "dash-secret"), [&](const aura::mqtt::Message& m) {
    if (m.topic.size() < 10 || m.topic.compare(m.topic.size() - 10, 10, "/decisions") != 0) return;
    std::lock_guard lock(mutex);
    ++received;
    cv.notify_all();
  });
  dashboard.subscribe("aura/+/decisions", 1);
  dashboard.start();
  wait_connected(dashboard);
  std::vector<std::unique_ptr<aura::host::MqttPublisher>> cells;
  for (int c = 0; c < kCells; ++c) {
    aura::host::MqttPublishOptions o;
    o.broker = options(broker.port(), "cell_" + std::to_string(c), "cell-secret");
    o.cell = "cell_" + std::to_string(c);
    cells.push_back(std::make_unique<aura::host::MqttPublisher>(o, nullptr));
  }
  for (auto& c : cells)
    for (int i = 0; i < 2000 && !c->connected(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the dashboard's subscription granted
  const json row = {{"t", 12.5}, {"cycle", 125}, {"decision", "EXECUTE_ACTION"}, {"action", "move_resin_to_workplace"},
                    {"confidence", 0.9}, {"trace", {"safety ok", "step add_resin done", "resin not at workplace"}}};
  double total_s = 0;
  std::uint64_t total = 0;
  for (auto _ : state) {
    std::uint64_t start_count = 0;
    {
      std::lock_guard lock(mutex);
      start_count = received;
    }
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (auto& c : cells)
      threads.emplace_back([&, p = c.get()] {
        for (int i = 0; i < per_cell; ++i) p->row("decisions.jsonl", row);
      });
    for (auto& t : threads) t.join();
    std::unique_lock lock(mutex);
    const std::uint64_t want = start_count + static_cast<std::uint64_t>(kCells * per_cell);
    if (!cv.wait_for(lock, std::chrono::seconds(30), [&] { return received >= want; })) {
      state.SkipWithError("not every decision arrived within 30 s");
      break;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(s);
    total_s += s;
    total += static_cast<std::uint64_t>(kCells * per_cell);
  }
  std::uint64_t dropped = 0;
  for (auto& c : cells) dropped += c->dropped();
  if (total_s > 0) state.counters["decisions_per_s"] = static_cast<double>(total) / total_s;
  state.counters["dropped"] = static_cast<double>(dropped);
}
BENCHMARK(BM_PublishedDecisions4Cells)->Arg(2500)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
