#include "auraplug/support/task_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aura::support {

bool is_status(const std::string& status) {
  return std::find(std::begin(kStatuses), std::end(kStatuses), status) != std::end(kStatuses);
}

std::string describe(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return std::string("boolean ") + (value.get<bool>() ? "true" : "false");
    case nlohmann::json::value_t::string: return "string " + value.dump();
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return "integer " + value.dump();
    case nlohmann::json::value_t::number_float: return "number " + value.dump();
    case nlohmann::json::value_t::array: return "array";
    case nlohmann::json::value_t::object: return "object";
    default: return "a value";
  }
}

namespace {

std::vector<std::string> strings(const nlohmann::json& node, const char* key) {
  std::vector<std::string> out;
  if (auto it = node.find(key); it != node.end() && it->is_array())
    for (const auto& s : *it)
      if (s.is_string()) out.push_back(s.get<std::string>());
  return out;
}

std::string text(const nlohmann::json& node, const char* key) {
  auto it = node.find(key);
  return it != node.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::optional<double> number(const nlohmann::json& node, const char* key) {
  auto it = node.find(key);
  if (it == node.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

bool is_integral(const nlohmann::json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return true;
  if (!v.is_number_float()) return false;
  const double d = v.get<double>();
  return std::isfinite(d) && std::floor(d) == d;
}

}  // namespace

TaskModel TaskModel::from_read_task(const nlohmann::json& task) {
  if (!task.is_object()) throw std::invalid_argument("read_task: expected a JSON object");
  TaskModel out;
  out.name = text(task, "name");
  out.task_dir = text(task, "task_dir");
  const nlohmann::json* profile = nullptr;
  if (auto p = task.find("profile"); p != task.end() && p->is_object()) {
    profile = &*p;
    out.sop = text(*p, "sop");
    if (auto w = p->find("workflow_config"); w != p->end() && w->is_object() && w->contains("monitors") &&
                                             (*w)["monitors"].is_array())
      for (const auto& m : (*w)["monitors"]) {
        if (!m.is_object() || text(m, "plugin").empty()) continue;
        const std::string plugin = text(m, "plugin"), name = text(m, "name");
        out.monitor_plugins[name.empty() ? plugin : name] = plugin;
      }
  }
  auto dag = task.find("dag");
  if (dag == task.end() || !dag->is_object() || !dag->contains("nodes") || !(*dag)["nodes"].is_array())
    throw std::invalid_argument("read_task: /dag/nodes: expected an array of DAG nodes");
  out.dag = *dag;
  for (const auto& node : (*dag)["nodes"]) {
    if (!node.is_object() || !node.contains("id") || !node["id"].is_string())
      throw std::invalid_argument("read_task: /dag/nodes: a node has no string id");
    out.steps.push_back(Step{node["id"].get<std::string>(), text(node, "description"), text(node, "phase"),
                             strings(node, "depends_on"), strings(node, "visual_cues")});
  }
  if (auto schema = task.find("state_schema"); schema != task.end() && schema->is_object()) {
    out.state_schema = *schema;
    if (auto vars = schema->find("variables"); vars != schema->end() && vars->is_object()) {
      for (const auto& [name, v] : vars->items()) {
        if (!v.is_object()) continue;
        out.variables[name] = Variable{text(v, "type"), strings(v, "values"), number(v, "minimum"),
                                       number(v, "maximum"), text(v, "description"), strings(v, "owners")};
      }
    }
  }
  if (profile) {
    if (auto owners = profile->find("field_owners"); owners != profile->end() && owners->is_object())
      for (auto it = owners->begin(); it != owners->end(); ++it)
        if (auto v = out.variables.find(it.key()); v != out.variables.end() && v->second.owners.empty())
          v->second.owners = strings(*owners, it.key().c_str());
  }
  return out;
}

const Step* TaskModel::step(const std::string& id) const {
  for (const auto& s : steps)
    if (s.id == id) return &s;
  return nullptr;
}

std::string TaskModel::check_value(const std::string& variable, const nlohmann::json& value) const {
  auto it = variables.find(variable);
  if (it == variables.end()) return "unknown state variable \"" + variable + "\"";
  const Variable& v = it->second;
  if (value.is_string() && value.get<std::string>() == "unknown") return {};
  const auto bounds = [&]() -> std::string {
    const double d = value.get<double>();
    if ((v.minimum && d < *v.minimum) || (v.maximum && d > *v.maximum)) {
      return "found " + describe(value) + ", expected a value in [" +
             (v.minimum ? nlohmann::json(*v.minimum).dump() : std::string("-inf")) + ", " +
             (v.maximum ? nlohmann::json(*v.maximum).dump() : std::string("inf")) + "]";
    }
    return {};
  };
  if (v.type == "boolean") return value.is_boolean() ? std::string() : "found " + describe(value) + ", expected boolean";
  if (v.type == "integer") return is_integral(value) ? bounds() : "found " + describe(value) + ", expected integer";
  if (v.type == "number") return value.is_number() ? bounds() : "found " + describe(value) + ", expected number";
  if (v.type == "string") return value.is_string() ? std::string() : "found " + describe(value) + ", expected string";
  if (v.type == "enum") {
    if (value.is_string() && std::find(v.values.begin(), v.values.end(), value.get<std::string>()) != v.values.end())
      return {};
    std::string list;
    for (const auto& s : v.values) list += (list.empty() ? "" : ", ") + s;
    return "found " + describe(value) + ", expected one of " + list;
  }
  return {};
}

}  // namespace aura::support
