// aura/host/mqtt_publisher.hpp -- a published run (aura-host --mqtt-publish HOST:PORT):
// the cell's decisions, status and snapshots on an MQTT broker, for a site dashboard or
// a logger that follows any number of cells (docs/distributed.md).
//
// Topics under <prefix>/<cell>/:
//   decisions  every decisions.jsonl row, QoS 1, not retained;
//   status     retained, QoS 1: {"cell", "state": "online"|"running"|"finished"|"offline",
//              "t", "frames", "decisions", "last_decision", "stopped_by"}: "online" on each
//              (re)connect, "running" every status_every_s of media time, "finished" at
//              the end; the broker publishes the last will "offline" (retained) when the
//              host dies without disconnecting;
//   snapshot   the world snapshot (snapshots.jsonl rows) at most every snapshot_every_s,
//              QoS 0.
// It is the run's CycleTap, passing everything on to `inner` (the recorder, or none).
// While the broker is away messages are dropped and counted (publish_dropped in the final
// status), never queued, and the cycle never waits for the network.
// THREAD: the CycleTap methods on the cycle thread; the client's own thread publishes
// "online" on connect.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "aura/mqtt/client.hpp"
#include "aura/runtime/cycle_tap.hpp"

namespace aura::host {

struct MqttPublishOptions {
  mqtt::ClientOptions broker;
  std::string prefix = "aura";
  std::string cell;
  double snapshot_every_s = 1.0;
  double status_every_s = 1.0;
};


class MqttPublisher final : public runtime::CycleTap {
 public:
  MqttPublisher(MqttPublishOptions options, std::shared_ptr<runtime::CycleTap> inner);
  ~MqttPublisher() override;

  void frames(const source::FrameSet& frames, double t) noexcept override;
  void row(std::string_view file, const nlohmann::json& row) noexcept override;
  void finished(const runtime::RunResult& result) noexcept override;
  void speech(const std::string& text, double t, double duration_s, std::shared_ptr<const std::string> wav) noexcept override {
    if (inner_) inner_->speech(text, t, duration_s, std::move(wav));  // the recorder's
  }

  std::string topic(const std::string& leaf) const { return options_.prefix + "/" + options_.cell + "/" + leaf; }
  std::uint64_t published() const { return published_.load(); }
  std::uint64_t dropped() const { return dropped_.load(); }
  bool connected() const { return client_->connected(); }

 private:
  void publish(const std::string& leaf, const nlohmann::json& body, int qos, bool retain);
  nlohmann::json status(const std::string& state) const;  // mutex_ held

  MqttPublishOptions options_;
  std::shared_ptr<runtime::CycleTap> inner_;
  mutable std::mutex mutex_;  // the status fields
  double t_ = 0.0;
  std::uint64_t frames_ = 0;
  std::uint64_t decisions_ = 0;
  std::string last_decision_;
  double last_status_t_ = -1e300;
  double last_snapshot_t_ = -1e300;
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::unique_ptr<mqtt::Client> client_;
};

}  // namespace aura::host
