// The mqtt monitor: evidence from remote monitors over an MQTT broker.
//
// It subscribes to <prefix>/<cell>/evidence/<monitor> (auraplug/mqtt/remote_evidence.hpp
// for the message) and emits each accepted patch through host->emit_evidence from the
// MQTT network thread, which plugin.h allows ("THREAD: any thread, until stop/destroy
// returns"): the host queues it and its single writer applies it, so remote evidence
// waits for no frame. stop() takes the emit lock and marks the instance stopped, so no
// emit can follow it. on_frame reports the health: once the broker has been away longer
// than connect_grace_s it fails (the runtime counts the failures and marks the monitor
// degraded; the capability "recovers" lets a later successful call clear that), and
// every status_every_s it emits extensions.mqtt with the connection, the per-sender
// clock offsets and the refusal counters. With clock_sync, on_frame also publishes the
// clock pings when due, and each sender's pongs (clock_sync.hpp) set its offset.
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"
#include "auraplug/mqtt/config.hpp"
#include "auraplug/mqtt/remote_evidence.hpp"
#include "auraplug/support/json.hpp"
#include "auraplug/support/run.hpp"

namespace aura::mqtt_monitor {

namespace {

// The task folder, against which relative tls files resolve ("": the working directory,
// for a host that predates read_run).
std::string task_dir(const sdk::Host& host, std::string_view who) {
  const std::optional<nlohmann::json> run = support::read_run_if_any(host, who);
  return run ? support::run_task_dir(*run, "") : "";
}

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

class MqttMonitor final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "mqtt";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Evidence from remote monitors over MQTT (<prefix>/<cell>/evidence/<monitor>), clock offset estimated, "
      "old evidence refused";
  static constexpr const char* kConfigSchema = aura::mqtt_monitor::kConfigSchema;

  MqttMonitor(sdk::Host host, std::string_view config_json)
      : Monitor(host),
        config_(parse_config(support::parse_object_or_throw(config_json, kName, "config"), task_dir(host, kName))),
        evidence_(config_.evidence) {
    if (config_.clock_sync) sync_.emplace(*config_.clock_sync);
  }

  ~MqttMonitor() override { stop(); }

  std::string capabilities() const override { return R"({"recovers": true})"; }

  void start() override {
    std::lock_guard lock(emit_mutex_);
    stopped_ = false;
    down_since_ = std::chrono::steady_clock::now();
    client_ = std::make_unique<mqtt::Client>(
        config_.broker, [this](const mqtt::Message& m) { on_message(m); },
        [this](const mqtt::ConnectionEvent& e) { on_connection(e); });
    for (const std::string& filter : config_.topic_filters()) client_->subscribe(filter, config_.qos);
    if (sync_)
      for (const std::string& filter : config_.pong_filters()) client_->subscribe(filter, 0);
    client_->start();
    host().info("mqtt: subscribing to " + nlohmann::json(config_.topic_filters()).dump() + " on " + broker_name());
  }

  void stop() override {
    std::unique_ptr<mqtt::Client> client;
    {
      std::lock_guard lock(emit_mutex_);
      stopped_ = true;
      client = std::move(client_);
    }
    client.reset();  // joins the network thread; its handlers see stopped_
  }

  void on_frame(const sdk::Frame&) override {
    const auto now = std::chrono::steady_clock::now();
    bool connected = false;
    std::string why;
    nlohmann::json status;
    {
      std::lock_guard lock(emit_mutex_);
      connected = client_ && client_->connected();
      if (connected) down_since_.reset();
      else if (!down_since_) down_since_ = now;
      if (!client_) why = "not started";
      else if (!connected) why = client_->last_error();
      if (connected && sync_)
        if (const auto ping = sync_->ping_due(unix_now_s())) client_->publish(config_.ping_topic(), *ping, 0, false);
      if (!last_status_ || now - *last_status_ >= std::chrono::duration<double>(config_.status_every_s) ||
          connected != last_connected_) {
        last_status_ = now;
        last_connected_ = connected;
        status = {{"extensions", {{"mqtt", {{"cell", config_.cell}, {"broker", broker_name()}, {"connected", connected},
                                             {"senders", evidence_.status()}}}}}};
        if (sync_) status["extensions"]["mqtt"]["clock_sync"] = sync_->status();
      }
    }
    if (!status.is_null() && host().emit_evidence(status.dump()) != AURA_OK)
      host().warn("mqtt: the host refused the status evidence");
    if (!connected && down_since_ &&
        now - *down_since_ > std::chrono::duration<double>(config_.connect_grace_s))
      throw sdk::Error(AURA_ERROR, "mqtt: broker " + broker_name() + " unreachable" + (why.empty() ? "" : ": " + why));
  }

 private:
  std::string broker_name() const {
    return (config_.broker.tls ? "tls://" : "") + config_.broker.host + ":" + std::to_string(config_.broker.port);
  }

  void on_connection(const mqtt::ConnectionEvent& e) {
    if (e.connected) host().info("mqtt: connected to " + broker_name());
    else host().warn("mqtt: " + broker_name() + ": " + e.reason);
  }

  void on_message(const mqtt::Message& m) {
    const double arrival = unix_now_s();
    std::lock_guard lock(emit_mutex_);
    if (stopped_) return;
    if (sync_ && m.topic.rfind(pong_prefix(), 0) == 0) return on_pong(m.topic.substr(pong_prefix().size()), m.payload, arrival);
    const Verdict v = evidence_.take(m.topic, m.payload, arrival);
    if (!v.patch) {
      host().warn("mqtt: refused: " + v.refusal);
      return;
    }
    const SenderStats& s = evidence_.senders().at(v.sender);
    if (s.accepted == 1) host().info("mqtt: first evidence from '" + v.sender + "', clock offset " +
                                     std::to_string(v.offset_s) + " s");
    const aura_status status = host().emit_evidence(v.patch->dump());
    if (status != AURA_OK) host().warn("mqtt: the host refused evidence from '" + v.sender + "': " + sdk::status_name(status));
  }

  std::string pong_prefix() const { return config_.prefix + "/" + config_.cell + "/clock/pong/"; }

  // Under emit_mutex_.
  void on_pong(const std::string& sender, const std::string& payload, double arrival) {
    const bool first = !sync_->estimate(sender);
    if (const std::string refusal = sync_->take_pong(sender, payload, arrival); !refusal.empty()) {
      host().warn("mqtt: refused: " + refusal);
      return;
    }
    const ClockSample best = *sync_->estimate(sender);
    evidence_.set_synced_offset(sender, best.offset_s);
    if (first)
      host().info("mqtt: clock of '" + sender + "' synchronised: offset " + std::to_string(best.offset_s) +
                  " s (+/- " + std::to_string(best.delay_s / 2.0) + " s)");
  }

  Config config_;
  std::mutex emit_mutex_;  // evidence_, sync_, stopped_, client_, the status fields
  std::optional<ClockSync> sync_;
  RemoteEvidence evidence_;
  bool stopped_ = true;
  std::unique_ptr<mqtt::Client> client_;
  std::optional<std::chrono::steady_clock::time_point> down_since_;
  std::optional<std::chrono::steady_clock::time_point> last_status_;
  bool last_connected_ = false;
};

}  // namespace aura::mqtt_monitor

AURA_PLUGIN(aura::mqtt_monitor::MqttMonitor)
