// What the task says about itself for plugins and tools: the read_task JSON and DOT output
// (the CLI's summary and PNG rendering are aura/host/task_report.hpp).
#include <sstream>

#include "aura/task/loader.hpp"

namespace aura::task {

nlohmann::json to_read_task_json(const Task& task) {
  return nlohmann::json{{"name", task.name},
                        {"task_dir", task.dir.string()},
                        {"dag", task.dag_json},
                        {"profile", task.profile_json},
                        {"state_schema", task.state_schema_json},
                        {"skills", task.skills_json},
                        {"scene", task.scene_json},
                        {"named_positions", task.named_positions_json}};
}

namespace {

std::string dot_quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string dag_to_dot(const Task& task) {
  std::ostringstream out;
  out << "digraph " << dot_quote(task.name) << " {\n";
  out << "  rankdir=LR;\n  compound=true;\n";
  out << "  node [shape=box, style=\"rounded,filled\", fontname=\"Helvetica\", fontsize=10];\n";
  out << "  label=" << dot_quote(task.name + (task.dag.description.empty() ? "" : ": " + task.dag.description))
      << ";\n  labelloc=t;\n";
  auto fill = [](Assignee a) {
    switch (a) {
      case Assignee::human: return "#dbe9f6";
      case Assignee::robot: return "#f9dcc4";
      case Assignee::either: return "#e2f0d9";
    }
    return "white";
  };
  std::size_t cluster = 0;
  for (const Phase& phase : task.dag.phases) {
    out << "  subgraph cluster_" << cluster++ << " {\n";
    out << "    label=" << dot_quote(phase.id) << ";\n    style=\"rounded,dashed\";\n";
    for (const Node* node : task.dag.nodes_in_phase(phase.id)) {
      std::string shape;
      if (node->id == task.dag.start) shape = ", shape=oval";
      else if (task.dag.is_terminal(node->id)) shape = ", shape=doubleoctagon";
      out << "    " << dot_quote(node->id) << " [label=" << dot_quote(node->id + "\n(" + to_string(node->assignee) + ")")
          << ", fillcolor=\"" << fill(node->assignee) << "\"" << shape << "];\n";
    }
    out << "  }\n";
  }
  for (const Node& node : task.dag.nodes)
    for (const std::string& dep : node.depends_on) out << "  " << dot_quote(dep) << " -> " << dot_quote(node.id) << ";\n";
  out << "}\n";
  return out.str();
}

}  // namespace aura::task
