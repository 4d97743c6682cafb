#include "aura/plugin/task_plugins.hpp"

#include <algorithm>
#include <array>

#include "aura/plugin/errors.hpp"
#include "aura/plugin/isolation.hpp"

namespace aura::plugin {
namespace {

void create_instance(const PluginUse& use, const nlohmann::json& config, std::shared_ptr<const LoadedPlugin> plugin,
                     HostServices& services, TaskPlugins& out) {
  // An isolated plugin's instance gets the config its runner needs, the use's inside.
  const nlohmann::json created = plugin->isolated() ? isolated_config(*plugin, use.name, config, use.isolation) : config;
  switch (use.kind) {
    case Kind::monitor:
      out.monitors.push_back(std::make_unique<MonitorInstance>(std::move(plugin), use.name, created, services));
      break;
    case Kind::skill_executor:
      out.skill_executors.push_back(
          std::make_unique<SkillExecutorInstance>(std::move(plugin), use.name, created, services));
      break;
    case Kind::decision_engine:
      out.decision_engine = std::make_unique<DecisionEngineInstance>(std::move(plugin), use.name, created, services);
      break;
  }
}

bool declares_mode(const LoadedPlugin& plugin) {
  const nlohmann::json& schema = plugin.info().config_schema;
  if (!schema.is_object()) return false;
  const auto properties = schema.find("properties");
  return properties != schema.end() && properties->is_object() && properties->contains("mode");
}

}  // namespace

nlohmann::json creation_config(const PluginUse& use, const LoadedPlugin& plugin) {
  if (use.kind != Kind::decision_engine || use.mode.empty()) return use.config;
  if (!declares_mode(plugin)) {
    throw PluginError(ErrorCode::config_invalid, "\"mode\": \"" + use.mode + "\" is set, but decision engine \"" + use.plugin +
                      "\" declares no \"mode\" in its config schema, so it cannot honour it; remove \"mode\"");
  }
  nlohmann::json config = use.config.is_object() ? use.config : nlohmann::json::object();
  config["mode"] = use.mode;
  return config;
}

TaskPlugins instantiate_task_plugins(const WorkflowConfig& workflow, const std::string& profile_file,
                                     Registry& registry, HostServices& services) {
  TaskPlugins out;
  for (const PluginUse* use : workflow.all()) {
    InstanceRow row{use->name, to_string(use->kind), use->plugin, "-", "-", "disabled"};
    if (!use->enabled) {
      out.rows.push_back(std::move(row));
      continue;
    }
    row.status = "error";
    const std::string where = profile_file + ": " + use->pointer + ": ";
    try {
      auto plugin = use->isolation.process
                        ? load_isolated_plugin(registry.search_path().find(use->plugin), use->plugin, use->kind)
                        : registry.load(use->plugin);
      row.version = plugin->info().version;
      row.path = plugin->info().path.string();
      const nlohmann::json config = creation_config(*use, *plugin);
      const auto diagnostics = validate_config(*plugin, config, profile_file, use->pointer);
      for (const auto& d : diagnostics) {
        out.errors.push_back(d.file + ": " + d.pointer + ": invalid config for plugin \"" + use->plugin +
                             "\": " + d.message);
      }
      if (diagnostics.empty()) {
        row.status = plugin->isolated() ? "ok, isolated" : "ok";
        create_instance(*use, config, std::move(plugin), services, out);
      }
    } catch (const PluginError& e) {
      out.errors.push_back(where + e.what());
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

void write_instance_table(std::ostream& out, const std::vector<InstanceRow>& rows) {
  const std::array<const char*, 6> header{"INSTANCE", "KIND", "PLUGIN", "VERSION", "STATUS", "PATH"};
  std::array<std::size_t, 6> width{};
  for (std::size_t i = 0; i < header.size(); ++i) width[i] = std::char_traits<char>::length(header[i]);
  auto cells = [](const InstanceRow& r) {
    return std::array<const std::string*, 6>{&r.instance, &r.kind, &r.plugin, &r.version, &r.status, &r.path};
  };
  for (const auto& r : rows) {
    const auto c = cells(r);
    for (std::size_t i = 0; i < c.size(); ++i) width[i] = std::max(width[i], c[i]->size());
  }
  auto line = [&](const std::array<std::string, 6>& values) {
    std::string text;
    for (std::size_t i = 0; i < values.size(); ++i) {
      text += values[i];
      if (i + 1 < values.size()) text += std::string(width[i] - values[i].size() + 2, ' ');
    }
    out << text << '\n';
  };
  line({header[0], header[1], header[2], header[3], header[4], header[5]});
  for (const auto& r : rows) line({r.instance, r.kind, r.plugin, r.version, r.status, r.path});
}

}  // namespace aura::plugin
