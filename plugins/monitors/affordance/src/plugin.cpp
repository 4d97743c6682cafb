// The affordance monitor plugin: on every frame it is given, it reads the world snapshot,
// assesses every skill of the task (auraplug/affordance/affordance.hpp) and emits
// extensions.affordance when the assessment changed since its last patch.
#include <optional>
#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "auraplug/affordance/affordance.hpp"
#include "auraplug/support/json.hpp"
#include "auraplug/support/task.hpp"

namespace aura::affordance {

class AffordancePlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "affordance";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "The skills feasible now (preconditions, robot idle, objects reachable) and why the others are not";
  static constexpr const char* kConfigSchema = aura::affordance::kConfigSchema;

  AffordancePlugin(sdk::Host host, std::string_view config_json)
      : Monitor(host), task_(support::load_task(host, kName)), config_(make_config(config_json, task_)) {}

  void on_frame(const sdk::Frame&) override {
    const nlohmann::json snapshot = support::parse_or_throw(host().read_world(), kName, "read_world");
    nlohmann::json patch = to_evidence(assess(task_, config_, snapshot));
    if (last_ && *last_ == patch) return;
    if (host().emit_evidence(patch.dump()) != AURA_OK) host().warn("affordance: the host refused the evidence");
    last_ = std::move(patch);
  }

 private:
  static Config make_config(std::string_view config_json, const task::Task& task) {
    try {
      return parse_config(support::parse_or_throw(config_json, kName, "config"), task);
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
    }
  }

  task::Task task_;
  Config config_;
  std::optional<nlohmann::json> last_;
};

}  // namespace aura::affordance

AURA_PLUGIN(aura::affordance::AffordancePlugin)
