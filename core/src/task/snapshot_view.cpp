#include "aura/task/snapshot_view.hpp"

#include <algorithm>

namespace aura::task {

namespace {

const nlohmann::json& empty_array() {
  static const nlohmann::json value = nlohmann::json::array();
  return value;
}

const nlohmann::json& empty_object() {
  static const nlohmann::json value = nlohmann::json::object();
  return value;
}

const nlohmann::json* object_member(const nlohmann::json* object, std::string_view key) {
  if (!object || !object->is_object()) return nullptr;
  auto it = object->find(key);
  return it == object->end() ? nullptr : &*it;
}

std::string_view string_of(const nlohmann::json* value) {
  if (!value || !value->is_string()) return {};
  return value->get_ref<const std::string&>();
}

}  // namespace

SnapshotView::SnapshotView(const nlohmann::json& snapshot) : snapshot_(snapshot) {
  if (const auto* t = object_member(&snapshot_, "t"); t && t->is_number()) t_ = t->get<double>();
  state_ = object_member(&snapshot_, "state");
  objects_ = object_member(&snapshot_, "objects");
  agents_ = object_member(&snapshot_, "agents");
  robot_ = object_member(&snapshot_, "robot");
  steps_ = object_member(&snapshot_, "steps");
  skills_ = object_member(object_member(&snapshot_, "extensions"), "skills");
}

std::optional<Value> SnapshotView::lookup(std::string_view field) const {
  const auto dot = field.find('.');
  const nlohmann::json* value = nullptr;
  if (dot == std::string_view::npos) {
    value = object_member(state_, field);
  } else {
    const std::string_view head = field.substr(0, dot);
    const std::string_view rest = field.substr(dot + 1);
    if (head == "steps") {
      value = object_member(steps_, rest);
    } else if (head == "robot" && robot_) {
      value = object_member(robot_, rest);
    } else if (const auto* object = object_member(objects_, head)) {
      value = object_member(object, rest);
    } else if (const auto* agent = object_member(agents_, head)) {
      value = object_member(agent, rest);
    }
  }
  if (!value) return std::nullopt;
  return value_from_json(*value);
}

std::string_view SnapshotView::robot_status() const { return string_of(object_member(robot_, "status")); }

std::string_view SnapshotView::step(std::string_view id) const { return string_of(object_member(steps_, id)); }

std::string_view SnapshotView::object_string(std::string_view object, std::string_view attribute) const {
  return string_of(object_member(object_member(objects_, object), attribute));
}

SkillRun SnapshotView::skill_run(std::string_view skill) const {
  SkillRun run;
  const auto* entry = object_member(skills_, skill);
  if (!entry) return run;
  run.status = string_of(object_member(entry, "status"));
  if (const auto* runs = object_member(entry, "runs"); runs && runs->is_number_integer()) run.runs = runs->get<std::int64_t>();
  else if (!run.status.empty()) run.runs = 1;
  if (const auto* recovered = object_member(entry, "recovered"); recovered && recovered->is_number_integer())
    run.recovered = std::clamp<std::int64_t>(recovered->get<std::int64_t>(), 0, run.runs);
  return run;
}

std::int64_t SnapshotView::argument_failures(std::string_view skill,
                                             const std::map<std::string, Value>& arguments) const {
  const auto* instances = object_member(object_member(skills_, skill), "instances");
  if (!instances || !instances->is_array() || instances->empty()) return 0;
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& [name, value] : arguments) parameters[name] = to_json(value);
  for (const auto& instance : *instances) {
    const auto* arguments = object_member(&instance, "parameters");
    if (!arguments || *arguments != parameters) continue;
    const auto* failures = object_member(&instance, "failures");
    const auto* recovered = object_member(&instance, "recovered");
    const std::int64_t failed = failures && failures->is_number_integer() ? failures->get<std::int64_t>() : 0;
    const std::int64_t forgiven = recovered && recovered->is_number_integer() ? recovered->get<std::int64_t>() : 0;
    return std::max<std::int64_t>(0, failed - forgiven);
  }
  return 0;
}

std::optional<double> SnapshotView::last_skill_end() const {
  std::optional<double> out;
  if (!skills_ || !skills_->is_object()) return out;
  for (const auto& [id, entry] : skills_->items()) {
    const auto* end = object_member(&entry, "last_end");
    if (end && end->is_number() && (!out || end->get<double>() > *out)) out = end->get<double>();
  }
  return out;
}

const nlohmann::json& SnapshotView::events() const {
  const auto* events = object_member(&snapshot_, "events");
  return events && events->is_array() ? *events : empty_array();
}

const nlohmann::json& SnapshotView::last_decision() const {
  const auto* decision = object_member(&snapshot_, "last_decision");
  return decision && decision->is_object() ? *decision : empty_object();
}

const nlohmann::json& SnapshotView::monitors() const {
  const auto* monitors = object_member(&snapshot_, "monitors");
  return monitors && monitors->is_object() ? *monitors : empty_object();
}

bool SnapshotView::complete() const {
  const auto* complete = object_member(&snapshot_, "complete");
  return complete && complete->is_boolean() && complete->get<bool>();
}

}  // namespace aura::task
