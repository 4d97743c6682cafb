// The hybrid_bt decision-engine plugin: the C ABI face of aura_hybrid_bt_core.
#include <memory>
#include <string>
#include <string_view>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/config.hpp"
#include "auraplug/hybrid_bt/engine.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/json/diagnostic.hpp"
#include "aura/task/loader.hpp"
#include "auraplug/support/json.hpp"

namespace {

using aura::hybrid_bt::CompiledTree;
using aura::hybrid_bt::Engine;
using aura::support::parse_object_or_throw;

CompiledTree compile_for_host(const aura::sdk::Host& host, std::string_view config_json) {
  const nlohmann::json config_value = parse_object_or_throw(config_json, "hybrid_bt", "the decision engine config");
  const nlohmann::json task_json = parse_object_or_throw(host.read_task(), "hybrid_bt", "read_task");
  const auto dir = task_json.find("task_dir");
  if (dir == task_json.end() || !dir->is_string())
    throw aura::sdk::Error(AURA_INVALID_ARGUMENT, "read_task: missing \"task_dir\", expected the task folder's absolute path");
  // The same --set overrides as the host applied, so both see one task.
  aura::task::LoadOptions options;
  if (auto overrides = task_json.find("overrides"); overrides != task_json.end() && overrides->is_array()) {
    for (const auto& item : *overrides) {
      if (!item.is_string())
        throw aura::sdk::Error(AURA_INVALID_ARGUMENT, "read_task: /overrides: found a non-string, expected \"key.path=value\"");
      options.overrides.push_back(item.get<std::string>());
    }
  }
  try {
    const auto config = aura::hybrid_bt::parse_engine_config(config_value, "decision_engine config");
    auto task = std::make_shared<const aura::task::Task>(aura::task::load_task(dir->get<std::string>(), options));
    return aura::hybrid_bt::compile_tree(std::move(task), config);
  } catch (const aura::DiagnosticError& error) {
    throw aura::sdk::Error(AURA_INVALID_ARGUMENT, error.what());
  }
}

class HybridBtEngine final : public aura::sdk::DecisionEngine {
 public:
  static constexpr const char* kName = "hybrid_bt";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Hybrid behaviour tree compiled from the task (safety, reactive, dispatch, model fallback, idle)";
  static inline const char* const kConfigSchema = aura::hybrid_bt::engine_config_schema();

  HybridBtEngine(aura::sdk::Host host, std::string_view config_json)
      : DecisionEngine(host),
        engine_(compile_for_host(host, config_json), [host](const std::string& request) { return host.model_chat(request); }) {
    host.info(std::string("hybrid_bt: ") + std::to_string(engine_.tree().node_count()) + " nodes, mode " +
              aura::hybrid_bt::to_string(engine_.tree().config.mode));
  }

  std::string decide(std::string_view world_json) override {
    const nlohmann::json snapshot = parse_object_or_throw(world_json, "hybrid_bt", "the world snapshot");
    return engine_.decide(snapshot).to_json(engine_.tree().has_timers).dump();
  }

  void reset() override { engine_.reset(); }

  // The compiled tree (aura-host --tree): indented text, or Graphviz DOT.
  std::string describe(std::string_view format) override {
    if (format == "text") return aura::hybrid_bt::tree_to_text(engine_.tree());
    if (format == "dot") return aura::hybrid_bt::tree_to_dot(engine_.tree());
    throw aura::sdk::Error(AURA_NOT_SUPPORTED,
                           "hybrid_bt describes its tree as \"text\" or \"dot\", not \"" + std::string(format) + "\"");
  }

 private:
  Engine engine_;
};

}  // namespace

AURA_PLUGIN(HybridBtEngine)
