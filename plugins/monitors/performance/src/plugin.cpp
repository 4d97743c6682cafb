// The performance monitor plugin: on every frame it is given, it reads the world snapshot
// and feeds the tracker (auraplug/performance/tracker.hpp); classified failures become
// skill_failure events, extensions.performance and, per robot_error_on, a robot error that
// the task's safety rules can act on.
#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "auraplug/performance/tracker.hpp"
#include "auraplug/support/json.hpp"
#include "auraplug/support/task.hpp"

namespace aura::performance {

class PerformancePlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "performance";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Skill runs against their estimated duration and observed effects: not_started, stalled, effect_not_observed, dropped_object";
  static constexpr const char* kConfigSchema = aura::performance::kConfigSchema;

  PerformancePlugin(sdk::Host host, std::string_view config_json)
      : Monitor(host),
        task_(support::load_task(host, kName)),
        tracker_(task_, parse_config(support::parse_or_throw(config_json, kName, "config"))) {}

  void on_frame(const sdk::Frame&) override {
    const auto patch = tracker_.observe(support::parse_or_throw(host().read_world(), kName, "read_world"));
    if (!patch) return;
    if (patch->contains("events"))
      for (const auto& e : (*patch)["events"]) host().warn("performance: " + e.dump());
    if (host().emit_evidence(patch->dump()) != AURA_OK) host().warn("performance: the host refused the evidence");
  }

 private:
  task::Task task_;
  Tracker tracker_;
};

}  // namespace aura::performance

AURA_PLUGIN(aura::performance::PerformancePlugin)
