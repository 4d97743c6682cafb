// The affordance monitor plugin: on every frame it is given, it reads the world snapshot,
// assesses every skill of the task (aura/affordance/affordance.hpp) and emits
// extensions.affordance when the assessment changed since its last patch.
#include <optional>
#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/affordance/affordance.hpp"
#include "aura/json/diagnostic.hpp"
#include "aura/json/parse.hpp"
#include "aura/task/loader.hpp"

namespace aura::affordance {
namespace {

nlohmann::json parse_or_throw(std::string_view text, const char* what) {
  try {
    return json::parse_text_or_throw(text, what);
  } catch (const std::exception& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("affordance: ") + e.what());
  }
}

// The task as the host loaded it: its folder and the same --set overrides.
task::Task load(const sdk::Host& host) {
  try {
    return task::load_task_from_read_task(host.read_task());
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("affordance: ") + e.what());
  }
}

}  // namespace

class AffordancePlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "affordance";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "The skills feasible now (preconditions, robot idle, objects reachable) and why the others are not";
  static constexpr const char* kConfigSchema = aura::affordance::kConfigSchema;

  AffordancePlugin(sdk::Host host, std::string_view config_json)
      : Monitor(host), task_(load(host)), config_(make_config(config_json, task_)) {}

  void on_frame(const sdk::Frame&) override {
    const nlohmann::json snapshot = parse_or_throw(host().read_world(), "read_world");
    nlohmann::json patch = to_evidence(assess(task_, config_, snapshot));
    if (last_ && *last_ == patch) return;
    sdk::check(host().emit_evidence(patch.dump()), "affordance: emit_evidence");
    last_ = std::move(patch);
  }

 private:
  static Config make_config(std::string_view config_json, const task::Task& task) {
    try {
      return parse_config(parse_or_throw(config_json, "config"), task);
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
