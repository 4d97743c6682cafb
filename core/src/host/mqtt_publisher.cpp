#include "aura/host/mqtt_publisher.hpp"

#include <stdexcept>

#include <spdlog/spdlog.h>

#include "aura/runtime/runtime.hpp"

namespace aura::host {

MqttPublisher::MqttPublisher(MqttPublishOptions options, std::shared_ptr<runtime::CycleTap> inner)
    : options_(std::move(options)), inner_(std::move(inner)) {
  if (options_.cell.empty() || options_.cell.find_first_of("/+#") != std::string::npos)
    throw std::invalid_argument("--cell: found \"" + options_.cell + "\", expected a name without / + #");
  mqtt::ClientOptions broker = options_.broker;
  broker.will = mqtt::Will{topic("status"), nlohmann::json{{"cell", options_.cell}, {"state", "offline"}}.dump(), 1, true};
  client_ = std::make_unique<mqtt::Client>(broker, mqtt::Client::MessageHandler{}, [this](const mqtt::ConnectionEvent& e) {
    if (!e.connected) {
      spdlog::warn("mqtt publish: {}:{}: {}", options_.broker.host, options_.broker.port, e.reason);
      return;
    }
    spdlog::info("mqtt publish: connected to {}:{}{}, cell '{}' under {}", options_.broker.host, options_.broker.port,
                 options_.broker.tls ? " over TLS" : "", options_.cell, topic(""));
    std::lock_guard lock(mutex_);
    publish("status", status("online"), 1, true);
  });
  client_->start();
}

MqttPublisher::~MqttPublisher() = default;

nlohmann::json MqttPublisher::status(const std::string& state) const {
  return {{"cell", options_.cell},       {"state", state},         {"t", t_},
          {"frames", frames_},           {"decisions", decisions_}, {"last_decision", last_decision_},
          {"published", published_.load()}, {"publish_dropped", dropped_.load()}};
}

void MqttPublisher::publish(const std::string& leaf, const nlohmann::json& body, int qos, bool retain) {
  if (client_->publish(topic(leaf), body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), qos, retain))
    ++published_;
  else
    ++dropped_;
}

void MqttPublisher::frames(const source::FrameSet& frames, double t) noexcept {
  if (inner_) inner_->frames(frames, t);
  try {
    std::lock_guard lock(mutex_);
    t_ = t;
    ++frames_;
    if (t - last_status_t_ < options_.status_every_s) return;
    last_status_t_ = t;
    publish("status", status("running"), 1, true);
  } catch (const std::exception& e) {
    spdlog::error("mqtt publish: status: {}", e.what());
  }
}

void MqttPublisher::row(std::string_view file, const nlohmann::json& row) noexcept {
  if (inner_) inner_->row(file, row);
  try {
    if (file == "decisions.jsonl") {
      {
        std::lock_guard lock(mutex_);
        ++decisions_;
        last_decision_ = row.value("decision", row.value("type", ""));
      }
      nlohmann::json body = row;
      body["cell"] = options_.cell;
      publish("decisions", body, 1, false);
    } else if (file == "snapshots.jsonl") {
      std::lock_guard lock(mutex_);
      if (t_ - last_snapshot_t_ < options_.snapshot_every_s - 1e-9) return;
      last_snapshot_t_ = t_;
      publish("snapshot", row, 0, false);
    }
  } catch (const std::exception& e) {
    spdlog::error("mqtt publish: a {} row: {}", std::string(file), e.what());
  }
}

void MqttPublisher::finished(const runtime::RunResult& result) noexcept {
  if (inner_) inner_->finished(result);
  try {
    std::lock_guard lock(mutex_);
    nlohmann::json s = status("finished");
    s["stopped_by"] = result.stopped_by;
    publish("status", s, 1, true);
    spdlog::info("mqtt publish: {} messages published, {} dropped while the broker was away", published_.load(),
                 dropped_.load());
  } catch (const std::exception& e) {
    spdlog::error("mqtt publish: final status: {}", e.what());
  }
}

}  // namespace aura::host
