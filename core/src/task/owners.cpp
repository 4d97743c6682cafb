// Field owners and monitors' writes: the load-time checks, replay's derived writes and the
// --check warning about fields two monitors write without an owner.
#include "aura/task/owners.hpp"

#include <algorithm>
#include <set>

#include "owners_check.hpp"

namespace aura::task {

using detail::child;
using detail::Document;
using nlohmann::json;

namespace {

std::string quoted(const std::string& text) { return json(text).dump(-1, ' ', false, json::error_handler_t::replace); }

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out.empty() ? "(none)" : out;
}

bool is_step(const std::string& path) { return path.rfind("steps.", 0) == 0; }

class OwnersCheck {
 public:
  OwnersCheck(const Task& task, const Document& profile, bool fields_known, std::vector<Diagnostic>& out)
      : task_(task), profile_(profile), fields_known_(fields_known), out_(out) {
    for (const auto& use : task.profile.workflow.monitors)
      if (use.enabled) enabled_.push_back(use.name);
  }

  void state_owners(const Document& state) {
    for (const Variable& variable : task_.state.variables) {
      const std::string at = child(child("/variables", variable.name), "owners");
      for (std::size_t i = 0; i < variable.owners.size(); ++i) owner(state, child(at, i), variable.owners[i]);
    }
  }

  void field_owners() {
    for (const auto& [path, owners] : task_.profile.field_owners) {
      const std::string at = child("/field_owners", path);
      if (fields_known_) {
        if (is_step(path)) {
          out_.push_back(profile_.at(at, "found the DAG step " + quoted(path) +
                                             ", expected a state variable, object or agent field (steps advance by their "
                                             "own rule and have no owners)"));
          continue;
        }
        if (!task_.field_type(path)) {
          out_.push_back(profile_.at(at, "found " + quoted(path) + ", expected a field of the task: a state variable, "
                                         "<object>.location, <object>.<attribute> or <robot>.status"));
          continue;
        }
        if (const Variable* variable = task_.state.find(path); variable && !variable->owners.empty()) {
          out_.push_back(profile_.at(at, "found owners of " + quoted(path) + " here and in state_schema.json (/variables/" +
                                             path + "/owners), expected them in one place"));
          continue;
        }
      }
      for (std::size_t i = 0; i < owners.size(); ++i) owner(profile_, child(at, i), owners[i]);
    }
  }

  void writes() {
    if (!fields_known_) return;
    for (const auto& use : task_.profile.workflow.monitors) {
      for (std::size_t i = 0; i < use.writes.size(); ++i) {
        const std::string& path = use.writes[i];
        if (!task_.field_type(path))
          out_.push_back(profile_.at(child(child(use.pointer, "writes"), i),
                                     "found " + quoted(path) + ", expected a field of the task: a state variable, "
                                                               "<object>.<attribute>, <robot>.status or steps.<node>"));
      }
    }
  }

 private:
  void owner(const Document& doc, const std::string& at, const std::string& name) {
    for (const auto& use : task_.profile.workflow.monitors) {
      if (use.name != name) continue;
      if (!use.enabled)
        out_.push_back(doc.at(at, "found the monitor " + quoted(name) + ", which is disabled in workflow_config (" +
                                      use.pointer + "), expected an enabled monitor: " + join(enabled_)));
      return;
    }
    out_.push_back(doc.at(at, "found " + quoted(name) + ", expected the name of an enabled monitor of the profile's "
                                                        "workflow_config: " + join(enabled_)));
  }

  const Task& task_;
  const Document& profile_;
  bool fields_known_;
  std::vector<Diagnostic>& out_;
  std::vector<std::string> enabled_;
};

bool owned_by_replay(const Task& task, const std::vector<std::string>& owners) {
  for (const auto& use : task.profile.workflow.monitors)
    if (use.plugin == kReplayPlugin && std::find(owners.begin(), owners.end(), use.name) != owners.end()) return true;
  return false;
}

}  // namespace

namespace detail {

void check_owners(const Task& task, const Document* state, const Document& profile, bool fields_known,
                  std::vector<Diagnostic>& out) {
  OwnersCheck check(task, profile, fields_known, out);
  if (state) check.state_owners(*state);
  check.field_owners();
  check.writes();
}

}  // namespace detail

std::vector<std::string> replay_variables(const Task& task, const PluginUse& replay) {
  std::vector<std::string> out;
  if (replay.config.is_object()) {
    if (auto listed = replay.config.find("variables"); listed != replay.config.end() && listed->is_array()) {
      for (const auto& name : *listed)
        if (name.is_string()) out.push_back(name.get<std::string>());
      return out;
    }
  }
  const auto owners = task.field_owners();
  for (const Variable& variable : task.state.variables) {
    auto owned = owners.find(variable.name);
    if (owned == owners.end() || owned_by_replay(task, owned->second)) out.push_back(variable.name);
  }
  return out;
}

std::map<std::string, std::vector<std::string>> monitor_writes(const Task& task) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& use : task.profile.workflow.monitors) {
    if (!use.enabled) continue;
    std::vector<std::string> fields = use.writes;
    if (use.plugin == kReplayPlugin && fields.empty()) {
      fields = replay_variables(task, use);
      for (const Node& node : task.dag.nodes) fields.push_back("steps." + node.id);
    }
    if (!fields.empty()) out.emplace(use.name, std::move(fields));
  }
  return out;
}

std::vector<Diagnostic> shared_write_warnings(const Task& task) {
  const auto owners = task.field_owners();
  std::map<std::string, std::vector<const PluginUse*>> writers;  // field -> monitors, profile order
  const auto writes = monitor_writes(task);
  for (const auto& use : task.profile.workflow.monitors) {
    auto it = writes.find(use.name);
    if (!use.enabled || it == writes.end()) continue;
    for (const auto& field : std::set<std::string>(it->second.begin(), it->second.end())) writers[field].push_back(&use);
  }
  std::vector<Diagnostic> out;
  for (const auto& [field, uses] : writers) {
    if (uses.size() < 2 || owners.count(field)) continue;
    std::vector<std::string> names;
    for (const auto* use : uses) names.push_back(use->name);
    const bool variable = task.state.find(field) != nullptr;
    std::string message = "the monitors " + join(names) + " all write " + quoted(field) +
                          " and none owns it, so within a cycle the one with the highest priority wins and across "
                          "cycles the latest; expected one owner: " +
                          (variable ? "\"owners\": [\"" + names.front() + "\"] on the variable in state_schema.json or "
                                    : std::string()) +
                          "\"field_owners\": {" + quoted(field) + ": [\"" + names.front() + "\"]} in the profile";
    const std::string pointer = uses.back()->writes.empty() ? uses.back()->pointer : child(uses.back()->pointer, "writes");
    out.push_back(Diagnostic{task.files.profile.string(), pointer, 0, 0, std::move(message)});
  }
  return out;
}

}  // namespace aura::task
