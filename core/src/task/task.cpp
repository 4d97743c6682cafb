// Queries on a loaded Task: lookups, topological order, field types and initial values.
#include "aura/task/task.hpp"

#include <algorithm>
#include <set>

namespace aura::task {

namespace {
template <typename T>
const T* find_by_id(const std::vector<T>& items, std::string_view id) {
  for (const T& item : items)
    if (item.id == id) return &item;
  return nullptr;
}

const std::vector<std::string>& robot_statuses() {
  static const std::vector<std::string> values = {"idle", "busy", "error", "unavailable"};
  return values;
}

const std::vector<std::string>& step_statuses() {
  static const std::vector<std::string> values = {"pending", "in_progress", "completed"};
  return values;
}
}  // namespace

const char* to_string(Assignee assignee) {
  switch (assignee) {
    case Assignee::human: return "human";
    case Assignee::robot: return "robot";
    case Assignee::either: return "either";
  }
  return "?";
}

const char* to_string(StepStatus status) {
  switch (status) {
    case StepStatus::pending: return "pending";
    case StepStatus::in_progress: return "in_progress";
    case StepStatus::completed: return "completed";
  }
  return "?";
}

const char* to_string(VariableType type) {
  switch (type) {
    case VariableType::boolean: return "boolean";
    case VariableType::integer: return "integer";
    case VariableType::number: return "number";
    case VariableType::string: return "string";
    case VariableType::enumeration: return "enum";
  }
  return "?";
}

const char* to_string(AgentKind kind) { return kind == AgentKind::robot ? "robot" : "human"; }

const char* to_string(ParameterKind kind) {
  switch (kind) {
    case ParameterKind::object: return "object";
    case ParameterKind::region: return "region";
    case ParameterKind::location: return "location";
    case ParameterKind::string: return "string";
    case ParameterKind::number: return "number";
    case ParameterKind::integer: return "integer";
    case ParameterKind::boolean: return "boolean";
  }
  return "?";
}

const char* to_string(ReactiveRule::Trigger trigger) {
  switch (trigger) {
    case ReactiveRule::Trigger::gesture: return "gesture";
    case ReactiveRule::Trigger::utterance: return "utterance";
    case ReactiveRule::Trigger::timer: return "timer";
    case ReactiveRule::Trigger::event: return "event";
  }
  return "?";
}

// ---- Dag ---------------------------------------------------------------------------------

const Node* Dag::find(std::string_view id) const { return find_by_id(nodes, id); }
const Phase* Dag::find_phase(std::string_view id) const { return find_by_id(phases, id); }

bool Dag::is_terminal(std::string_view id) const {
  return std::find(terminal.begin(), terminal.end(), id) != terminal.end();
}

std::vector<const Node*> Dag::nodes_in_phase(std::string_view phase) const {
  std::vector<const Node*> out;
  for (const Node& node : nodes)
    if (node.phase == phase) out.push_back(&node);
  return out;
}

std::vector<std::string> Dag::topological_order() const {
  // Kahn's algorithm; among ready nodes the one earliest in the file goes first.
  std::vector<std::size_t> missing(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (const std::string& dep : nodes[i].depends_on)
      if (find(dep)) ++missing[i];
  std::vector<bool> done(nodes.size(), false);
  std::vector<std::string> order;
  order.reserve(nodes.size());
  while (order.size() < nodes.size()) {
    std::size_t pick = nodes.size();
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (!done[i] && missing[i] == 0) {
        pick = i;
        break;
      }
    if (pick == nodes.size()) break;  // a cycle: the loader reports it; return the acyclic part
    done[pick] = true;
    order.push_back(nodes[pick].id);
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (const std::string& dep : nodes[i].depends_on)
        if (dep == nodes[pick].id) --missing[i];
  }
  return order;
}

// ---- StateSchema, Scene ------------------------------------------------------------------

FieldType Variable::field_type() const {
  FieldType out;
  switch (type) {
    case VariableType::boolean: out.type = ValueType::boolean; break;
    case VariableType::integer: out.type = ValueType::integer; break;
    case VariableType::number: out.type = ValueType::number; break;
    case VariableType::string: out.type = ValueType::string; break;
    case VariableType::enumeration:
      out.type = ValueType::string;
      out.allowed = values;
      break;
  }
  out.minimum = minimum;
  out.maximum = maximum;
  return out;
}

const Variable* StateSchema::find(std::string_view name) const {
  for (const Variable& variable : variables)
    if (variable.name == name) return &variable;
  return nullptr;
}

const Region* Scene::find_region(std::string_view id) const { return find_by_id(regions, id); }
const Object* Scene::find_object(std::string_view id) const { return find_by_id(objects, id); }
const Agent* Scene::find_agent(std::string_view id) const { return find_by_id(agents, id); }

std::vector<std::string> Scene::location_values() const {
  std::vector<std::string> out;
  for (const Region& region : regions) out.push_back(region.id);
  for (const Agent& agent : agents) out.push_back(agent.id);
  out.emplace_back("unknown");
  return out;
}

// ---- Task --------------------------------------------------------------------------------

const Skill* Task::find_skill(std::string_view id) const { return find_by_id(skills, id); }

std::optional<FieldType> Task::field_type(std::string_view field) const {
  if (const Variable* variable = state.find(field)) return variable->field_type();
  const std::size_t dot = field.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::string_view head = field.substr(0, dot);
  const std::string_view tail = field.substr(dot + 1);
  if (tail.find('.') != std::string_view::npos) return std::nullopt;
  if (head == "steps") {
    if (!dag.find(tail)) return std::nullopt;
    return FieldType{ValueType::string, step_statuses(), std::nullopt, std::nullopt};
  }
  if (const Object* object = scene.find_object(head)) {
    if (tail == "location") return FieldType{ValueType::string, scene.location_values(), std::nullopt, std::nullopt};
    auto it = object->attributes.find(std::string(tail));
    if (it == object->attributes.end()) return std::nullopt;
    FieldType type{type_of(it->second), {}, std::nullopt, std::nullopt};
    if (tail == "held_by") {
      for (const Agent& agent : scene.agents) type.allowed.push_back(agent.id);
      type.allowed.emplace_back("none");
    }
    return type;
  }
  if (const Agent* agent = scene.find_agent(head)) {
    if (tail == "status" && agent->kind == AgentKind::robot)
      return FieldType{ValueType::string, robot_statuses(), std::nullopt, std::nullopt};
  }
  return std::nullopt;
}

std::map<std::string, Value> Task::initial_fields() const {
  std::map<std::string, Value> out;
  for (const Variable& variable : state.variables) out.emplace(variable.name, variable.default_value);
  for (const Object& object : scene.objects) {
    out.emplace(object.id + ".location", Value(object.location));
    for (const auto& [name, value] : object.attributes) out.emplace(object.id + "." + name, value);
  }
  for (const Agent& agent : scene.agents)
    if (agent.kind == AgentKind::robot) out.emplace(agent.id + ".status", Value(agent.status.empty() ? std::string("idle") : agent.status));
  for (const Node& node : dag.nodes) out.emplace("steps." + node.id, Value(std::string("pending")));
  return out;
}

std::map<std::string, std::vector<std::string>> Task::field_owners() const {
  std::map<std::string, std::vector<std::string>> out = profile.field_owners;
  for (const Variable& variable : state.variables)
    if (!variable.owners.empty()) out.emplace(variable.name, variable.owners);
  return out;
}

}  // namespace aura::task
