#include "aura/host/task_report.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "aura/task/loader.hpp"

namespace aura::host {

namespace {

std::string describe_variable(const task::Variable& v) {
  std::string out = task::to_string(v.type);
  if (v.type == task::VariableType::enumeration) {
    out += " {";
    for (std::size_t i = 0; i < v.values.size(); ++i) out += (i ? "|" : "") + v.values[i];
    out += "}";
  }
  if (v.minimum || v.maximum)
    out += " [" + (v.minimum ? task::format_value(task::Value(*v.minimum)) : std::string("-inf")) + ", " +
           (v.maximum ? task::format_value(task::Value(*v.maximum)) : std::string("inf")) + "]";
  out += " = " + task::describe_value(v.default_value);
  return out;
}

void write_use(std::ostream& out, const char* role, const task::PluginUse& use) {
  out << "    " << std::left << std::setw(16) << role << use.name << " (plugin " << use.plugin;
  if (!use.mode.empty()) out << ", mode " << use.mode;
  out << ")" << (use.enabled ? "" : "  [disabled]") << "\n";
}

}  // namespace

void write_summary(std::ostream& out, const task::Task& task) {
  out << "task " << task.name << " (" << task.dir.string() << ")\n";
  out << "  DAG: " << task.dag.nodes.size() << " nodes in " << task.dag.phases.size() << " phases, start "
      << task.dag.start << ", terminal";
  for (const std::string& t : task.dag.terminal) out << " " << t;
  out << "\n";
  for (const task::Phase& phase : task.dag.phases) {
    const auto nodes = task.dag.nodes_in_phase(phase.id);
    out << "    " << std::left << std::setw(22) << phase.id << nodes.size() << ":";
    for (const task::Node* node : nodes) out << " " << node->id;
    out << "\n";
  }
  std::size_t automatic = 0;
  for (const task::Skill& skill : task.skills) automatic += skill.auto_dispatch() ? 1 : 0;
  out << "  skills: " << task.skills.size() << " (" << automatic << " dispatched automatically)\n";
  for (const task::Skill& skill : task.skills) {
    out << "    " << std::left << std::setw(32) << skill.id << std::setw(10) << skill.category;
    if (skill.instance_of) out << " instance of " << *skill.instance_of;
    if (skill.auto_dispatch()) {
      out << " after";
      for (const std::string& step : skill.trigger_after_steps) out << " " << step;
      if (!skill.preconditions.always_true()) out << " if " << skill.preconditions.to_string();
    }
    out << "\n";
  }
  out << "  state variables: " << task.state.variables.size() << "\n";
  for (const task::Variable& v : task.state.variables) out << "    " << std::left << std::setw(34) << v.name << describe_variable(v) << "\n";
  out << "  scene: " << task.scene.regions.size() << " regions, " << task.scene.objects.size() << " objects, "
      << task.scene.agents.size() << " agents, " << task.scene.relations.size() << " relations\n";
  out << "  named positions: " << task.named_positions.size() << "\n";
  out << "  safety rules: " << task.profile.safety_rules.size() << ", reactive rules: " << task.profile.reactive_rules.size()
      << ", model endpoints: " << task.profile.model_endpoints.size() << "\n";
  const auto& workflow = task.profile.workflow;
  std::size_t active = 0;
  for (const auto* use : workflow.all()) active += use->enabled ? 1 : 0;
  out << "  plugins: " << active << " active of " << workflow.all().size() << "\n";
  for (const auto& use : workflow.monitors) write_use(out, "monitor", use);
  if (workflow.decision_engine) write_use(out, "decision engine", *workflow.decision_engine);
  for (const auto& use : workflow.skill_executors) write_use(out, "skill executor", use);
}

void write_dag_png(const task::Task& task, const std::filesystem::path& png) {
  const std::filesystem::path dot_file = std::filesystem::path(png).concat(".dot.tmp");
  {
    std::ofstream out(dot_file, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + dot_file.string());
    out << task::dag_to_dot(task);
  }
  std::string output = png.string(), input = dot_file.string();
  std::string program = "dot", format = "-Tpng", flag = "-o";
  char* argv[] = {program.data(), format.data(), flag.data(), output.data(), input.data(), nullptr};
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, "dot", nullptr, nullptr, argv, ::environ);
  if (spawned != 0) {
    std::filesystem::remove(dot_file);
    throw std::runtime_error(std::string("cannot run Graphviz dot (") + std::strerror(spawned) +
                             "); install graphviz or use the DOT output instead");
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::filesystem::remove(dot_file);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("Graphviz dot failed to render " + output + " (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
}

}  // namespace aura::host
