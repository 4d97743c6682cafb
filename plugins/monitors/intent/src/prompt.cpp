#include "auraplug/intent/prompt.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

namespace aura::intent {

using support::TaskModel;

const char* const kDefaultPrompt = R"prompt(You monitor a person performing the task "{{task}}" from a workspace camera.

Standard operating procedure:
{{sop}}

The task's steps (a DAG; a step can only be completed after the steps it depends on):
{{steps}}

State variables to set:
{{state_schema}}

Previous state:
{{previous_state}}
{{perception}}
You are given {{frames}}.

Answer with one JSON object:
- "steps": every step id above, each "completed", "in_progress" or "pending";
- "current_action": the step being done now, or "idle";
- "next_action": the step expected next, or "none";
- "next_action_confidence": your confidence in next_action, from 0 to 1;
- "state": every state variable above, with a value of its type;
- "reasoning": one or two sentences on what you see.
Mark a step completed only when the frames or the previous state show it done.)prompt";

namespace {
const char* const kPlaceholders[] = {"task", "sop", "steps", "state_schema", "previous_state", "perception", "frames"};

bool known(const std::string& name) {
  return std::find(std::begin(kPlaceholders), std::end(kPlaceholders), name) != std::end(kPlaceholders);
}

int line_of(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}
}  // namespace

std::vector<std::string> check_template(const std::string& text) {
  std::vector<std::string> out;
  std::string list;
  for (const char* p : kPlaceholders) list += (list.empty() ? "" : ", ") + std::string("{{") + p + "}}";
  for (std::size_t pos = text.find("{{"); pos != std::string::npos; pos = text.find("{{", pos + 2)) {
    const std::size_t end = text.find("}}", pos + 2);
    if (end == std::string::npos) {
      out.push_back("line " + std::to_string(line_of(text, pos)) + ": \"{{\" without a closing \"}}\"");
      break;
    }
    const std::string name = text.substr(pos + 2, end - pos - 2);
    if (!known(name))
      out.push_back("line " + std::to_string(line_of(text, pos)) + ": unknown placeholder {{" + name + "}}; known: " +
                    list);
  }
  return out;
}

std::string render(const std::string& text, const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t from = 0;
  for (std::size_t pos = text.find("{{"); pos != std::string::npos; pos = text.find("{{", from)) {
    const std::size_t end = text.find("}}", pos + 2);
    if (end == std::string::npos) break;
    out.append(text, from, pos - from);
    auto it = values.find(text.substr(pos + 2, end - pos - 2));
    if (it != values.end()) out += it->second;
    from = end + 2;
  }
  out.append(text, from, std::string::npos);
  return out;
}

std::string describe_steps(const TaskModel& task) {
  std::string out;
  for (const auto& s : task.steps) {
    out += "- " + s.id;
    if (!s.phase.empty()) out += " [" + s.phase + "]";
    if (!s.description.empty()) out += ": " + s.description;
    if (!s.depends_on.empty()) {
      out += " (after";
      for (const auto& d : s.depends_on) out += " " + d;
      out += ")";
    }
    if (!s.visual_cues.empty()) {
      out += " Cues:";
      for (std::size_t i = 0; i < s.visual_cues.size(); ++i) out += (i ? "; " : " ") + s.visual_cues[i];
      out += ".";
    }
    out += "\n";
  }
  return out;
}

std::string describe_state_schema(const TaskModel& task) {
  std::string out;
  for (const auto& [name, v] : task.variables) {
    out += "- " + name + ": " + v.type;
    if (v.type == "enum") {
      out += " {";
      for (std::size_t i = 0; i < v.values.size(); ++i) out += (i ? "|" : "") + v.values[i];
      out += "}";
    }
    if (v.minimum || v.maximum)
      out += " in [" + (v.minimum ? nlohmann::json(*v.minimum).dump() : std::string("-inf")) + ", " +
             (v.maximum ? nlohmann::json(*v.maximum).dump() : std::string("inf")) + "]";
    if (!v.description.empty()) out += ": " + v.description;
    out += "\n";
  }
  return out;
}

}  // namespace aura::intent
