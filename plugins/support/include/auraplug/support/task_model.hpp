// auraplug/support/task_model.hpp -- what the intent and replay monitors need of a task: the
// DAG steps (in file order, with their dependencies and descriptions) and the typed state
// variables, read from host->read_task's JSON, plus the checks both monitors apply before
// a step status or a state value becomes evidence (the same rules as the world model's:
// a known step and status; a known variable whose value has the schema's type, enum value
// and bounds; "unknown" is accepted for any variable).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::support {

inline constexpr const char* kStatuses[] = {"pending", "in_progress", "completed"};
bool is_status(const std::string& status);

struct Step {
  std::string id;
  std::string description;
  std::string phase;
  std::vector<std::string> depends_on;
  std::vector<std::string> visual_cues;
};

struct Variable {
  std::string type;  // boolean | integer | number | string | enum
  std::vector<std::string> values;  // enum
  std::optional<double> minimum, maximum;
  std::string description;
  // The monitors that alone may write it: state_schema's "owners" or the profile's
  // "field_owners" entry for it; empty = any source (docs/world-model.md, Field owners).
  std::vector<std::string> owners = {};
};

struct TaskModel {
  std::string name;
  std::string task_dir;
  std::string sop;
  std::vector<Step> steps;                      // DAG file order
  std::map<std::string, Variable> variables;    // state_schema.variables
  std::map<std::string, std::string> monitor_plugins;  // workflow_config.monitors: instance name -> plugin
  nlohmann::json dag = nlohmann::json::object();           // as in the task files
  nlohmann::json state_schema = nlohmann::json::object();

  // From host->read_task's JSON ({name, task_dir, dag, profile, state_schema, ...}).
  // Throws std::invalid_argument naming the missing or malformed member.
  static TaskModel from_read_task(const nlohmann::json& task);

  const Step* step(const std::string& id) const;
  // Empty when `value` may be written to `variable`; else "found ..., expected ...".
  std::string check_value(const std::string& variable, const nlohmann::json& value) const;
};

// "string \"yes\"", "integer 3", "object", ... for messages.
std::string describe(const nlohmann::json& value);

}  // namespace aura::support
