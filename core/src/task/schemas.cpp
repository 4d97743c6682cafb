// Compiles the embedded schemas once (thread-safe static initialisation).
#include "schemas.hpp"

#include <map>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "schemas_embedded.hpp"

namespace aura::task::detail {

const std::vector<TaskFileSchema>& schema_texts() {
  static const std::vector<TaskFileSchema> schemas = {
      {"task_dag.json", kTaskDagSchema},           {"task_profile.json", kTaskProfileSchema},
      {"state_schema.json", kStateSchemaSchema},   {"robot_skills.json", kRobotSkillsSchema},
      {"initial_scene.json", kInitialSceneSchema}, {"named_positions.json", kNamedPositionsSchema}};
  return schemas;
}

const aura::json::Schema& compiled_schema(std::string_view file) {
  static const std::map<std::string, aura::json::Schema, std::less<>> compiled = [] {
    std::map<std::string, aura::json::Schema, std::less<>> out;
    for (const TaskFileSchema& entry : schema_texts())
      out.emplace(std::string(entry.file), aura::json::Schema::compile(nlohmann::json::parse(entry.schema)));
    return out;
  }();
  auto it = compiled.find(file);
  if (it == compiled.end()) throw std::logic_error("no schema for " + std::string(file));
  return it->second;
}

}  // namespace aura::task::detail
