// The observed_progress monitor plugin: model-free intent from the frames (issue 24). Per
// frame it finds the hands (colour), reads the world model every world_every_s for
// perception's object positions and locations and the step statuses, runs the progress
// rules and, when the belief changed, emits it as intent evidence (steps, state) and logs it
// to intent.jsonl. It reads no event: nothing of the twin's ground truth reaches it.
#include <set>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "auraplug/observed_progress/config.hpp"
#include "auraplug/observed_progress/hands.hpp"
#include "auraplug/observed_progress/progress.hpp"
#include "auraplug/support/frame.hpp"
#include "auraplug/support/json.hpp"
#include "auraplug/support/output_log.hpp"
#include "auraplug/support/run.hpp"

namespace aura::observed_progress {
namespace {

constexpr const char* kPlugin = "observed_progress";

struct Loaded {
  support::TaskModel task;
  ProgressConfig config;
};

Loaded load(const sdk::Host& host, std::string_view config_json) {
  const nlohmann::json read = support::parse_object_or_throw(host.read_task(), kPlugin, "read_task's answer");
  nlohmann::json objects = nlohmann::json::object();
  const nlohmann::json scene = read.value("scene", nlohmann::json::object());
  for (const auto& o : scene.value("objects", nlohmann::json::array()))
    if (o.is_object() && o.contains("id")) objects[o["id"].get<std::string>()] = o;
  Loaded l;
  try {
    l.task = support::TaskModel::from_read_task(read);
  } catch (const std::invalid_argument& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string(kPlugin) + ": " + e.what());
  }
  try {  // its messages start "observed_progress config: <pointer>: "
    l.config = parse_config(support::parse_or_throw(config_json, kPlugin, "config"), l.task, objects);
  } catch (const std::invalid_argument& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
  }
  return l;
}

// Variables no other monitor owns (as the replay monitor decides).
std::set<std::string> writable(const support::TaskModel& task) {
  std::set<std::string> out;
  for (const auto& [id, v] : task.variables) {
    bool ok = v.owners.empty();
    for (const auto& owner : v.owners) {
      const auto p = task.monitor_plugins.find(owner);
      ok = ok || (p != task.monitor_plugins.end() && p->second == kPlugin);
    }
    if (ok) out.insert(id);
  }
  return out;
}

}  // namespace

class ObservedProgressMonitor final : public sdk::Monitor {
 public:
  static constexpr const char* kName = kPlugin;
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Model-free intent: step progress from the hands in the frame, perception's object locations, dwell times "
      "and the DAG's expected durations";
  static constexpr const char* kConfigSchema = aura::observed_progress::kConfigSchema;

  ObservedProgressMonitor(sdk::Host host, std::string_view config_json)
      : ObservedProgressMonitor(host, load(host, config_json)) {}

  void start() override { log_.open(); }
  void stop() override { log_.close(); }

  void on_frame(const sdk::Frame& frame) override {
    const double t = static_cast<double>(frame.timestamp_ns) / 1e9;
    if (!last_world_ || t - *last_world_ >= world_every_s_ || t < *last_world_) {
      tracker_.set_world(WorldView::from_snapshot(support::parse_or_throw(host().read_world(), kName, "read_world's answer")));
      last_world_ = t;
    }
    const std::vector<Hand> hands = finder_.find(support::bgr_of(frame, kName));
    if (!tracker_.update(t, hands) && sent_) return;
    sent_ = true;
    if (host().emit_evidence(tracker_.evidence().dump()) != AURA_OK) host().warn("observed_progress: the host refused the evidence");
    if (log_.is_open()) log_.write(tracker_.belief().record(t));
  }

  std::string capabilities() const override {
    nlohmann::json caps = {{"every_n_frames", 1}, {"slow", false}, {"streams", {"workspace"}}};
    if (latency_s_) caps["latency_s"] = *latency_s_;
    return caps.dump();
  }

 private:
  ObservedProgressMonitor(sdk::Host host, Loaded loaded)
      : Monitor(host),
        world_every_s_(loaded.config.world_every_s),
        latency_s_(loaded.config.latency_s),
        finder_(loaded.config.hands),
        log_(support::output_file(support::read_run(host, kName), loaded.config.log), kName),
        tracker_(loaded.config, loaded.task, writable(loaded.task)) {}

  double world_every_s_;
  std::optional<double> latency_s_;
  HandFinder finder_;
  support::OutputLog log_;
  ProgressTracker tracker_;
  std::optional<double> last_world_;
  bool sent_ = false;
};

}  // namespace aura::observed_progress

AURA_PLUGIN(aura::observed_progress::ObservedProgressMonitor)
