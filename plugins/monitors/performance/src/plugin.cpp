// The performance monitor plugin: on every frame it is given, it reads the world snapshot
// and feeds the tracker (aura/performance/tracker.hpp); classified failures become
// skill_failure events, extensions.performance and, per robot_error_on, a robot error that
// the task's safety rules can act on.
#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/json/parse.hpp"
#include "aura/performance/tracker.hpp"
#include "aura/task/loader.hpp"

namespace aura::performance {
namespace {

nlohmann::json parse_or_throw(std::string_view text, const char* what) {
  try {
    return json::parse_text_or_throw(text, what);
  } catch (const std::exception& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("performance: ") + e.what());
  }
}

// The task as the host loaded it: its folder and the same --set overrides.
task::Task load(const sdk::Host& host) {
  try {
    return task::load_task_from_read_task(host.read_task());
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("performance: ") + e.what());
  }
}

}  // namespace

class PerformancePlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "performance";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Skill runs against their estimated duration and observed effects: not_started, stalled, effect_not_observed, dropped_object";
  static constexpr const char* kConfigSchema = aura::performance::kConfigSchema;

  PerformancePlugin(sdk::Host host, std::string_view config_json)
      : Monitor(host), task_(load(host)), tracker_(task_, parse_config(parse_or_throw(config_json, "config"))) {}

  void on_frame(const sdk::Frame&) override {
    const auto patch = tracker_.observe(parse_or_throw(host().read_world(), "read_world"));
    if (!patch) return;
    if (patch->contains("events"))
      for (const auto& e : (*patch)["events"]) host().warn("performance: " + e.dump());
    sdk::check(host().emit_evidence(patch->dump()), "performance: emit_evidence");
  }

 private:
  task::Task task_;
  Tracker tracker_;
};

}  // namespace aura::performance

AURA_PLUGIN(aura::performance::PerformancePlugin)
