// aura/task/loader.hpp -- loading and validating a task folder, and what the host prints
// about it (aura-host --task DIR --check / --dag-dot).
//
// load_task() reads every file, validates each against its JSON Schema (the schemas are
// embedded in the library and published in core/src/task/schemas/), then runs the
// cross-file checks. It collects every problem and throws one aura::DiagnosticError
// listing all of them; each Diagnostic names the file, the JSON pointer (or YAML
// line:column) and what was found and expected. It never returns a partially valid task.
#pragma once

#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/task/task.hpp"

namespace aura::task {

struct LoadOptions {
  // Empty: the folder's task_profile.json|yaml. Otherwise profiles/<profile>.json|yaml, an
  // alternative profile of the same task (another goal, another set of plugins).
  std::string profile;
  // "key.path=value" edits of the profile applied before it is validated (aura-host
  // --set; see aura/task/overrides.hpp).
  std::vector<std::string> overrides;
};

// Throws aura::DiagnosticError (never empty) when anything is wrong.
Task load_task(const std::filesystem::path& dir, const LoadOptions& options = {});

// The task a host describes in its read_task answer (JSON with "task_dir" and the "--set"
// "overrides" it was loaded with), loaded again the same way: what a plugin that needs the
// typed task (skills, expressions) rather than its JSON calls. Throws DiagnosticError.
Task load_task_from_read_task(std::string_view read_task_json);

// A template skill (one with parameter_kinds) bound to arguments, as when the model asks
// for pick_and_place_item(cup, counter): parameters merged over the template's defaults,
// {param} tokens substituted in its preconditions and effects, which are then parsed and
// bound against the task. An instance or a plain skill is returned as it is when
// `arguments` is empty. Throws DiagnosticError (file robot_skills.json, pointer of the
// skill) for an unknown skill, a missing, unknown or ill-typed argument.
Skill instantiate_skill(const Task& task, std::string_view skill_id, const std::map<std::string, Value>& arguments);

// The file names of a task folder, and the schema each is validated against
// (src/task/schemas.hpp).
struct TaskFileSchema {
  std::string_view file;    // "task_dag.json"
  std::string_view schema;  // the JSON Schema text
};

// What plugins get from host->read_task: {"name", "task_dir", "dag", "profile",
// "state_schema", "skills", "scene", "named_positions"}, each a file's content as loaded.
nlohmann::json to_read_task_json(const Task& task);

// The DAG as Graphviz DOT, one cluster per phase (the paper's Figure 11).
std::string dag_to_dot(const Task& task);
// (aura-host renders it to PNG: aura/host/task_report.hpp.)

}  // namespace aura::task
