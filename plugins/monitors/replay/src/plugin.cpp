// The replay monitor plugin: aura_replay_core behind the C ABI. It emits the annotated (or
// streamed) step states and state variables as evidence at their times (only the variables
// it writes: none another monitor owns) and logs each emission to intent.jsonl in the run's
// output directory.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "auraplug/replay/replay.hpp"
#include "auraplug/support/json.hpp"
#include "auraplug/support/output_log.hpp"
#include "auraplug/support/run.hpp"

namespace aura::replay {
namespace {

eval::Annotations load(const std::filesystem::path& file, const support::TaskModel& task) {
  eval::Annotations annotations;
  try {
    annotations = eval::load_annotations(file.string());
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, support::prefixed("replay", e));
  }
  const auto problems = check_annotations(annotations, task, file.string());
  if (!problems.empty()) {
    std::string text;
    for (const auto& p : problems) text.append(text.empty() ? "" : "\n").append("replay: ").append(p);
    throw sdk::Error(AURA_INVALID_ARGUMENT, text);
  }
  return annotations;
}

}  // namespace

class ReplayMonitor final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "replay";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Replays an episode's annotated step states and state variables (or step_state events) as intent evidence, "
      "with a delay and seeded noise";
  static constexpr const char* kConfigSchema = aura::replay::kConfigSchema;

  ReplayMonitor(sdk::Host host, std::string_view config_json)
      : Monitor(host),
        config_(parse_config(support::parse_or_throw(config_json, kName, "config"))),
        task_(task_model(host)),
        replayer_(make_replayer(config_, task_)),
        run_(support::read_run(host, kName)),
        log_(support::output_file(run_, config_.log), kName) {
    if (config_.from == ReplayConfig::From::annotations) {
      const std::string task_dir = support::run_task_dir(run_, task_.task_dir);
      std::optional<std::filesystem::path> file;
      try {
        file = support::resolve_annotations(config_.annotations, run_, task_dir, "replay");
      } catch (const std::invalid_argument& e) {
        throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
      }
      if (file) replayer_.schedule_annotations(load(*file, task_));
    }
  }

  void start() override { log_.open(); }
  void stop() override { log_.close(); }

  void on_frame(const sdk::Frame& frame) override {
    auto belief = replayer_.take_due(frame.timestamp_ns);
    if (!belief) return;
    if (host().emit_evidence(replayer_.evidence(*belief).dump()) != AURA_OK)
      host().warn("replay: the host refused the evidence");
    if (!log_.is_open()) return;
    nlohmann::json record = belief->record(static_cast<double>(frame.timestamp_ns) / 1e9);
    if (config_.confidence) record["confidence"] = *config_.confidence;
    log_.write(record);
  }

  void on_event(std::string_view event_json) override {
    if (config_.from != ReplayConfig::From::events) return;
    const nlohmann::json event = support::parse_or_throw(event_json, kName, "an event");
    if (event.value("type", std::string()) != "step_state") return;
    try {
      replayer_.schedule_event(event);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + e.what());
    }
  }

  std::string capabilities() const override {
    nlohmann::json caps = {{"every_n_frames", 1}, {"slow", false}, {"streams", {"workspace"}}};
    if (config_.latency_s) caps["latency_s"] = *config_.latency_s;
    return caps.dump();
  }

 private:
  static support::TaskModel task_model(const sdk::Host& host) {
    try {
      return support::TaskModel::from_read_task(support::parse_or_throw(host.read_task(), kName, "read_task's answer"));
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + e.what());
    }
  }

  static Replayer make_replayer(const ReplayConfig& config, const support::TaskModel& task) {
    try {
      return Replayer(config, task);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + e.what());
    }
  }

  ReplayConfig config_;
  support::TaskModel task_;
  Replayer replayer_;
  nlohmann::json run_;
  support::OutputLog log_;
};

}  // namespace aura::replay

AURA_PLUGIN(aura::replay::ReplayMonitor)
