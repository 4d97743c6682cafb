// task_dag.json: the steps, their phases and dependencies (unique ids, known
// references, one start, terminal nodes nothing depends on, no cycles).
#include "loader_impl.hpp"

#include <algorithm>
#include <functional>

namespace aura::task::detail {

void Loader::build_dag(const Document& doc) {
  const json& j = doc.json;
  Dag& dag = task_.dag;
  dag.task = string_or(j, "task");
  dag.description = string_or(j, "description");
  dag.start = string_or(j, "start");
  dag.terminal = strings_of(j, "terminal");
  task_.name = dag.task;
  task_.dag_json = j;

  const std::map<std::string, std::string> phase_at = read_phases(doc);
  std::map<std::string, std::size_t> node_index;
  std::vector<std::size_t> file_index;  // dag.nodes[k] came from /nodes/file_index[k]
  read_nodes(doc, phase_at, node_index, file_index);
  if (dag.nodes.empty()) return;
  check_dependencies(doc, node_index, file_index);
  check_cycles(doc, node_index, file_index);
}

// Phase id -> the pointer of its first definition.
std::map<std::string, std::string> Loader::read_phases(const Document& doc) {
  Dag& dag = task_.dag;
  std::map<std::string, std::string> phase_at;  // id -> pointer
  if (const json* phases = member(doc.json, "phases"); phases && phases->is_array()) {
    for (std::size_t i = 0; i < phases->size(); ++i) {
      const json& p = (*phases)[i];
      Phase phase{string_or(p, "id"), string_or(p, "description")};
      if (phase.id.empty()) continue;
      const std::string at = child(child("/phases", i), "id");
      if (!phase_at.emplace(phase.id, at).second) {
        error(doc, at, "found the phase id " + quote_text(phase.id) + " again (first at " + phase_at[phase.id] +
                           "), expected unique phase ids");
        continue;
      }
      dag.phases.push_back(std::move(phase));
    }
  }
  return phase_at;
}

void Loader::read_nodes(const Document& doc, const std::map<std::string, std::string>& phase_at,
                        std::map<std::string, std::size_t>& node_index, std::vector<std::size_t>& file_index) {
  Dag& dag = task_.dag;
  const json* nodes = member(doc.json, "nodes");
  if (nodes && nodes->is_array()) {
    for (std::size_t i = 0; i < nodes->size(); ++i) {
      const json& n = (*nodes)[i];
      Node node;
      node.id = string_or(n, "id");
      node.description = string_or(n, "description");
      node.phase = string_or(n, "phase");
      node.depends_on = strings_of(n, "depends_on");
      node.visual_cues = strings_of(n, "visual_cues");
      const std::string assignee = string_or(n, "assignee", "human");
      node.assignee = assignee == "robot" ? Assignee::robot : assignee == "either" ? Assignee::either : Assignee::human;
      if (node.id.empty()) continue;
      const std::string at = child("/nodes", i);
      if (node_index.count(node.id)) {
        error(doc, child(at, "id"), "found the node id " + quote_text(node.id) + " again (first at /nodes/" +
                                        std::to_string(file_index[node_index[node.id]]) + "), expected unique node ids");
        continue;
      }
      if (!node.phase.empty() && !phase_at.count(node.phase) && !dag.phases.empty())
        error(doc, child(at, "phase"), "found the phase " + quote_text(node.phase) + ", expected one of the phases: " +
                                           join(phase_ids()));
      node_index.emplace(node.id, dag.nodes.size());
      file_index.push_back(i);
      dag.nodes.push_back(std::move(node));
    }
  }
}

// Every depends_on names another node, only the start node has none, and the terminal
// nodes are nodes nothing depends on.
void Loader::check_dependencies(const Document& doc, const std::map<std::string, std::size_t>& node_index,
                                const std::vector<std::size_t>& file_index) {
  const Dag& dag = task_.dag;
  const std::vector<std::string> ids = node_ids();
  for (std::size_t k = 0; k < dag.nodes.size(); ++k) {
    const Node& node = dag.nodes[k];
    const std::string at = child("/nodes", file_index[k]);
    for (std::size_t d = 0; d < node.depends_on.size(); ++d) {
      const std::string& dep = node.depends_on[d];
      const std::string dep_at = child(child(at, "depends_on"), d);
      if (dep == node.id) error(doc, dep_at, "found the node depending on itself, expected a dependency on another node");
      else if (!node_index.count(dep)) error(doc, dep_at, "found " + quote_text(dep) + ", expected a node id: " + join(ids));
    }
    if (node.depends_on.empty() && node.id != dag.start && !dag.start.empty())
      error(doc, at, "found node " + quote_text(node.id) + " with no depends_on, expected it to depend on " + quote_text(dag.start) +
                         " or another node (only the start node has no dependencies)");
  }

  if (!dag.start.empty()) {
    if (!node_index.count(dag.start)) {
      error(doc, "/start", "found " + quote_text(dag.start) + ", expected a node id: " + join(ids));
    } else if (const Node& start = dag.nodes[node_index.at(dag.start)]; !start.depends_on.empty()) {
      error(doc, child(child("/nodes", file_index[node_index.at(dag.start)]), "depends_on"),
            "found dependencies on the start node " + quote_text(dag.start) + ", expected none");
    }
  }
  std::set<std::string> depended_on;
  for (const Node& node : dag.nodes) depended_on.insert(node.depends_on.begin(), node.depends_on.end());
  for (std::size_t t = 0; t < dag.terminal.size(); ++t) {
    const std::string& id = dag.terminal[t];
    const std::string at = child("/terminal", t);
    if (!node_index.count(id)) error(doc, at, "found " + quote_text(id) + ", expected a node id: " + join(ids));
    else if (id == dag.start) error(doc, at, "found the start node listed as terminal, expected a different node");
    else if (depended_on.count(id))
      error(doc, at, "found terminal node " + quote_text(id) + " that other nodes depend on, expected a node nothing depends on");
  }
}

void Loader::check_cycles(const Document& doc, const std::map<std::string, std::size_t>& index, const std::vector<std::size_t>& file_index) {
  const std::vector<Node>& nodes = task_.dag.nodes;
  enum class Mark { none, active, done };
  std::vector<Mark> mark(nodes.size(), Mark::none);
  std::vector<std::size_t> path;
  std::set<std::string> reported;
  std::function<void(std::size_t)> visit = [&](std::size_t k) {
    mark[k] = Mark::active;
    path.push_back(k);
    for (std::size_t d = 0; d < nodes[k].depends_on.size(); ++d) {
      auto it = index.find(nodes[k].depends_on[d]);
      if (it == index.end() || it->second == k) continue;
      const std::size_t next = it->second;
      if (mark[next] == Mark::active) {
        auto from = std::find(path.begin(), path.end(), next);
        std::string cycle;
        for (auto p = from; p != path.end(); ++p) cycle += nodes[*p].id + " -> ";
        cycle += nodes[next].id;
        if (reported.insert(nodes[next].id).second)
          error(doc, child(child(child("/nodes", file_index[k]), "depends_on"), d),
                "found the dependency cycle " + cycle + ", expected an acyclic graph");
      } else if (mark[next] == Mark::none) {
        visit(next);
      }
    }
    path.pop_back();
    mark[k] = Mark::done;
  };
  for (std::size_t k = 0; k < nodes.size(); ++k)
    if (mark[k] == Mark::none) visit(k);
}

std::vector<std::string> Loader::node_ids() const {
  std::vector<std::string> out;
  for (const Node& node : task_.dag.nodes) out.push_back(node.id);
  return out;
}

std::vector<std::string> Loader::phase_ids() const {
  std::vector<std::string> out;
  for (const Phase& phase : task_.dag.phases) out.push_back(phase.id);
  return out;
}

}  // namespace aura::task::detail
