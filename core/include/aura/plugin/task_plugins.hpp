// aura/plugin/task_plugins.hpp -- every plugin instance a task's workflow_config names.
//
// instantiate_task_plugins() goes through the enabled uses in the order of
// WorkflowConfig::all(): loads the plugin through the Registry, checks the kind, validates
// the use's config against the plugin's schema, and creates the instance. It never stops
// at the first problem: every error is collected (one message per use) and every use gets
// a row for the summary table, so `aura-host --check` shows all mistakes in one run.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/task/workflow_config.hpp"

namespace aura::plugin {

// The workflow_config entries plugins are created from (task configuration).
using task::PluginUse;
using task::WorkflowConfig;

struct InstanceRow {
  std::string instance;
  std::string kind;
  std::string plugin;
  std::string version;  // "-" when not loaded
  std::string path;     // "-" when not loaded
  std::string status;   // "ok", "disabled" or "error"
};

struct TaskPlugins {
  std::vector<std::unique_ptr<MonitorInstance>> monitors;
  std::vector<std::unique_ptr<SkillExecutorInstance>> skill_executors;
  std::unique_ptr<DecisionEngineInstance> decision_engine;

  std::vector<InstanceRow> rows;    // one per use, in WorkflowConfig::all() order
  std::vector<std::string> errors;  // every problem, in the same order

  bool ok() const { return errors.empty(); }
};

// `profile_file` names the file the workflow_config came from, for config diagnostics.
// The instances keep a reference to `services`: it must outlive them.
TaskPlugins instantiate_task_plugins(const WorkflowConfig& workflow, const std::string& profile_file,
                                     Registry& registry, HostServices& services);

// The config a use's plugin is created with: the use's "config", and for a decision engine
// whose config schema declares a "mode" property, workflow_config.decision_engine.mode
// merged in as "mode". An engine that declares none is created with its config as written;
// a profile that names a mode for such an engine throws PluginError (the mode could not be
// honoured).
nlohmann::json creation_config(const PluginUse& use, const LoadedPlugin& plugin);

// A fixed-width text table of the rows (header line, then one line per row).
void write_instance_table(std::ostream& out, const std::vector<InstanceRow>& rows);

}  // namespace aura::plugin
