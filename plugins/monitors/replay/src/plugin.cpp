// The replay monitor plugin: aura_replay_core behind the C ABI. It emits the annotated (or
// streamed) step states and state variables as evidence at their times (only the variables
// it writes: none another monitor owns) and logs each emission to intent.jsonl in the run's
// output directory.
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/intent/run.hpp"
#include "aura/json/diagnostic.hpp"
#include "aura/replay/replay.hpp"

namespace aura::replay {
namespace {

nlohmann::json parse_json(std::string_view text, const char* what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error and out_of_range alike
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + what + " is not JSON: " + e.what());
  }
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

eval::Annotations load(const std::filesystem::path& file, const intent::TaskModel& task) {
  eval::Annotations annotations;
  try {
    annotations = eval::load_annotations(file.string());
  } catch (const DiagnosticError& e) {
    std::vector<std::string> lines;
    for (const auto& d : e.diagnostics()) lines.push_back("replay: " + d.to_string());
    throw sdk::Error(AURA_INVALID_ARGUMENT, join(lines));
  }
  auto problems = check_annotations(annotations, task, file.string());
  if (!problems.empty()) {
    for (auto& p : problems) p = "replay: " + p;
    throw sdk::Error(AURA_INVALID_ARGUMENT, join(problems));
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
        config_(parse_config(parse_json(config_json, "config"))),
        task_(task_model(host)),
        replayer_(make_replayer(config_, task_)) {
    const std::optional<std::string> run_text = host.read_run();
    if (!run_text) {
      throw sdk::Error(AURA_NOT_SUPPORTED,
                       "replay: this host does not describe the run (read_run needs AURA ABI 1.1); upgrade aura-host");
    }
    const nlohmann::json run = parse_json(*run_text, "read_run's answer");
    if (!run.is_object()) throw sdk::Error(AURA_ERROR, "replay: read_run's answer is not a JSON object");
    if (run.value("output_dir", nlohmann::json()).is_string() && !config_.log.empty())
      log_path_ = std::filesystem::path(run["output_dir"].get<std::string>()) / config_.log;
    if (config_.from == ReplayConfig::From::annotations) {
      const nlohmann::json dir = run.value("task_dir", nlohmann::json());
      const std::string task_dir = dir.is_string() ? dir.get<std::string>() : task_.task_dir;
      std::optional<std::filesystem::path> file;
      try {
        file = intent::resolve_annotations(config_.annotations, run, task_dir, "replay");
      } catch (const std::invalid_argument& e) {
        throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
      }
      if (file) replayer_.schedule_annotations(load(*file, task_));
    }
  }

  void start() override {
    if (!log_path_ || log_.is_open()) return;
    std::error_code ec;
    std::filesystem::create_directories(log_path_->parent_path(), ec);
    log_.open(*log_path_, std::ios::trunc);
    if (!log_) throw sdk::Error(AURA_ERROR, "replay: cannot write " + log_path_->string());
  }

  void stop() override {
    if (log_.is_open()) log_.close();
  }

  void on_frame(const sdk::Frame& frame) override {
    auto belief = replayer_.take_due(frame.timestamp_ns);
    if (!belief) return;
    sdk::check(host().emit_evidence(replayer_.evidence(*belief).dump()), "replay: emit_evidence");
    if (log_.is_open()) {
      log_ << belief->record(static_cast<double>(frame.timestamp_ns) / 1e9).dump() << '\n';
      log_.flush();
    }
  }

  void on_event(std::string_view event_json) override {
    if (config_.from != ReplayConfig::From::events) return;
    const nlohmann::json event = parse_json(event_json, "an event");
    if (event.value("type", std::string()) != "step_state") return;
    try {
      replayer_.schedule_event(event);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + e.what());
    }
  }

  std::string capabilities() const override {
    return R"({"every_n_frames": 1, "slow": false, "streams": ["workspace"]})";
  }

 private:
  static intent::TaskModel task_model(const sdk::Host& host) {
    try {
      return intent::TaskModel::from_read_task(parse_json(host.read_task(), "read_task's answer"));
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + e.what());
    }
  }

  static Replayer make_replayer(const ReplayConfig& config, const intent::TaskModel& task) {
    try {
      return Replayer(config, task);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("replay: ") + e.what());
    }
  }

  ReplayConfig config_;
  intent::TaskModel task_;
  Replayer replayer_;
  std::optional<std::filesystem::path> log_path_;
  std::ofstream log_;
};

}  // namespace aura::replay

AURA_PLUGIN(aura::replay::ReplayMonitor)
