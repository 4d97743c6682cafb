#include "aura/host/task_check.hpp"

#include <algorithm>
#include <set>

#include "aura/action/program.hpp"
#include "aura/twin/script.hpp"

namespace aura::host {

namespace {

namespace fs = std::filesystem;

std::string normal(const fs::path& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p, ec);
  return (ec ? p : absolute).lexically_normal().string();
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// The {key} values the prog executor runs a skill's program with: a template's parameters
// are chosen at run time (nullopt: a template check); an instance's are its template's
// overlaid with its own.
std::optional<std::map<std::string, std::string>> run_parameters(const task::Task& task, const task::Skill& skill) {
  if (!skill.instance_of && !skill.parameter_kinds.empty()) return std::nullopt;
  std::map<std::string, std::string> out;
  if (skill.instance_of)
    if (const task::Skill* base = task.find_skill(*skill.instance_of))
      out = action::parameters_from_json(base->definition.value("parameters", nlohmann::json::object()));
  for (auto& [key, value] : action::parameters_from_json(skill.definition.value("parameters", nlohmann::json::object())))
    out[key] = value;
  return out;
}

class ProgramCheck {
 public:
  explicit ProgramCheck(const task::Task& task) : task_(task) {}

  std::vector<Diagnostic> run() {
    try {
      positions_ = action::NamedPositions::from_json(task_.named_positions_json, task_.files.named_positions.string());
    } catch (const DiagnosticError& e) {
      return e.diagnostics();  // the loader reports these too; nothing can be checked without them
    }
    for (const task::Skill& skill : task_.skills) {
      if (!skill.program) continue;
      const fs::path file = task_.dir / *skill.program;
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) continue;  // the loader reports a missing program
      parse(file, run_parameters(task_, skill));
    }
    std::error_code ec;
    std::vector<fs::path> rest;
    for (const auto& entry : fs::directory_iterator(task_.dir / "programs", ec))
      if (entry.path().extension() == ".prog" && !reached_.count(normal(entry.path()))) rest.push_back(entry.path());
    std::sort(rest.begin(), rest.end());  // directory order is not defined
    for (const fs::path& file : rest)
      if (!reached_.count(normal(file))) parse(file, std::nullopt);
    return std::move(out_);
  }

 private:
  void parse(const fs::path& file, std::optional<std::map<std::string, std::string>> parameters) {
    action::ParseOptions options;
    options.positions = &positions_;
    options.parameters = std::move(parameters);
    reached_.insert(normal(file));
    action::ParseResult parsed = action::load_program(file, options);
    if (parsed.program)
      for (const action::Step& step : parsed.program->steps) reached_.insert(normal(step.file));
    for (Diagnostic& d : parsed.diagnostics)
      if (seen_.insert(d.to_string()).second) out_.push_back(std::move(d));
  }

  const task::Task& task_;
  action::NamedPositions positions_;
  std::set<std::string> reached_;  // program files parsed, directly or through call
  std::set<std::string> seen_;
  std::vector<Diagnostic> out_;
};

}  // namespace

std::vector<Diagnostic> check_task_programs(const task::Task& task) { return ProgramCheck(task).run(); }

std::vector<Diagnostic> check_twin_script(const task::Task& task) {
  std::error_code ec;
  if (!fs::exists(task.dir / "twin.json", ec)) return {};
  try {
    twin::load_script(task);
  } catch (const DiagnosticError& e) {
    return e.diagnostics();
  }
  return {};
}

StepStateSources step_state_sources(const task::Task& task) {
  StepStateSources out;
  const auto& engine = task.profile.workflow.decision_engine;
  if (engine && engine->enabled)
    for (const task::Skill& skill : task.skills)
      if (skill.auto_dispatch()) out.needed_by.push_back(skill.id);
  for (const auto& use : task.profile.workflow.monitors)
    if (use.step_states) (use.enabled ? out.enabled : out.disabled).push_back(use.name);
  return out;
}

std::optional<std::string> missing_step_states(const StepStateSources& sources) {
  if (sources.needed_by.empty() || !sources.enabled.empty()) return std::nullopt;
  std::string text = "no enabled monitor provides step states (a workflow_config monitor with \"step_states\": true), "
                     "but the decision engine dispatches " + join(sources.needed_by) +
                     " after DAG steps complete: no step will complete and none of these skills will run; ";
  if (!sources.disabled.empty())
    return text + "enable one of the listed step-state monitors (" + join(sources.disabled) +
           "), e.g. --set workflow_config.monitors." + sources.disabled.front() + ".enabled=true";
  return text + "add a monitor that writes the steps and mark its entry \"step_states\": true (docs/plugin-guide.md, "
                "\"Step states\")";
}

}  // namespace aura::host
