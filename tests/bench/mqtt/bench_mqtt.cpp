// MQTT evidence -> world model on loopback (issue #22): a remote monitor publishes a
// hand-layup evidence patch (QoS 1) through a real Mosquitto broker (password + ACL, the
// test fixture); the mqtt monitor's path takes it on the client's network thread (the
// message parsed, clock offset and age checked by RemoteEvidence) and the world model
// applies it. Per message: publish -> applied, reported as median_us / p99_us counters.
// Not included: the runtime's cycle, which applies queued evidence once per loop tick
// (docs/performance.md). Run:
//   build/<dir>/bin/bench_mqtt --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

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

}  // namespace
