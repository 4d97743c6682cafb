#include "aura/host/task_motions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "aura/action/program.hpp"
#include "aura/action/task_motion_check.hpp"

namespace aura::host {

namespace {

namespace fs = std::filesystem;
using Bindings = std::vector<std::map<std::string, std::string>>;

// The values a parameter of `kind` may take in this task; nullopt when they cannot be listed.
std::optional<std::vector<std::string>> values_of(const task::Task& task, task::ParameterKind kind) {
  std::vector<std::string> out;
  const bool objects = kind == task::ParameterKind::object || kind == task::ParameterKind::location;
  const bool regions = kind == task::ParameterKind::region || kind == task::ParameterKind::location;
  if (!objects && !regions) return std::nullopt;
  if (objects)
    for (const auto& o : task.scene.objects) out.push_back(o.id);
  if (regions)
    for (const auto& r : task.scene.regions) out.push_back(r.id);
  return out;
}

// Every binding of a template's parameters (over the fixed ones), or nullopt.
std::optional<Bindings> bindings_of(const task::Task& task, const task::Skill& skill) {
  std::map<std::string, std::string> fixed;
  const task::Skill* base = skill.instance_of ? task.find_skill(*skill.instance_of) : nullptr;
  if (base) fixed = action::parameters_from_json(base->definition.value("parameters", nlohmann::json::object()));
  for (auto& [k, v] : action::parameters_from_json(skill.definition.value("parameters", nlohmann::json::object())))
    fixed[k] = v;
  const auto& kinds = base && skill.parameter_kinds.empty() ? base->parameter_kinds : skill.parameter_kinds;
  Bindings out{fixed};
  for (const auto& [name, kind] : kinds) {
    if (fixed.count(name)) continue;
    const auto values = values_of(task, kind);
    if (!values) return std::nullopt;
    Bindings next;
    for (const auto& b : out)
      for (const auto& v : *values) {
        if (next.size() >= kMaxBindings) break;
        auto nb = b;
        nb[name] = v;
        next.push_back(std::move(nb));
      }
    out = std::move(next);
  }
  return out;
}

std::string normal(const fs::path& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p, ec);
  return (ec ? p : absolute).lexically_normal().string();
}

class MotionCheck {
 public:
  MotionCheck(const task::Task& task, action::TaskMotionChecker& checker, TaskMotionReport& report)
      : task_(task), checker_(checker), report_(report) {}

  void skill(const task::Skill& skill, const action::NamedPositions& positions) {
    const task::Skill* base = skill.instance_of ? task_.find_skill(*skill.instance_of) : nullptr;
    const auto program = skill.program ? skill.program : (base ? base->program : std::nullopt);
    if (!program) return;
    const fs::path file = task_.dir / *program;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return;
    reached_.insert(normal(file));
    const auto bindings = bindings_of(task_, skill);
    bool any = false;
    if (bindings)
      for (const auto& b : *bindings) any = run(file, positions, b) || any;
    if (!any) run(file, positions, std::nullopt);
  }

  void rest(const action::NamedPositions& positions) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(task_.dir / "programs", ec))
      if (entry.path().extension() == ".prog" && !reached_.count(normal(entry.path()))) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files)
      if (!reached_.count(normal(f))) run(f, positions, std::nullopt);
  }

 private:
  // One run; false when a binding does not parse (it is then not a run, and says nothing).
  bool run(const fs::path& file, const action::NamedPositions& positions,
           std::optional<std::map<std::string, std::string>> parameters) {
    action::ParseOptions options;
    options.positions = &positions;
    options.parameters = std::move(parameters);
    const action::ParseResult parsed = action::load_program(file, options);
    if (!parsed.program) return false;  // the parser's own diagnostics come from check_task_programs
    for (const auto& step : parsed.program->steps) reached_.insert(normal(step.file));
    const action::MotionCheckResult r = checker_.check(*parsed.program);
    ++report_.runs;
    report_.motions += r.motions;
    report_.min_clearance = std::min(report_.min_clearance, r.min_clearance);
    for (const Diagnostic& d : r.diagnostics)
      if (seen_.insert(d.to_string()).second) report_.diagnostics.push_back(d);
    return true;
  }

  const task::Task& task_;
  action::TaskMotionChecker& checker_;
  TaskMotionReport& report_;
  std::set<std::string> reached_, seen_;
};

// The planning settings of the task's prog executor (its config's "planning"; the plugin's
// schema checks their types when it loads), so --check plans what a run would plan.
action::MotionCheckOptions check_options(const task::Task& task) {
  action::MotionCheckOptions o;
  for (const task::PluginUse& e : task.profile.workflow.skill_executors) {
    if (e.plugin != "prog" || !e.config.is_object() || !e.config.contains("planning") || !e.config["planning"].is_object())
      continue;
    const nlohmann::json& p = e.config["planning"];
    if (p.contains("default") && p["default"].is_boolean()) o.plan_by_default = p["default"].get<bool>();
    if (p.contains("time_limit_s") && p["time_limit_s"].is_number()) o.planning.time_limit_s = p["time_limit_s"].get<double>();
    if (p.contains("seed") && p["seed"].is_number_unsigned()) o.planning.seed = p["seed"].get<std::uint32_t>();
    if (p.contains("span_rad") && p["span_rad"].is_number()) o.planning.span_rad = p["span_rad"].get<double>();
    break;
  }
  return o;
}

}  // namespace

TaskMotionReport check_task_motions(const task::Task& task) {
  TaskMotionReport report;
  report.min_clearance = std::numeric_limits<double>::infinity();
  action::NamedPositions positions;
  try {
    positions = action::NamedPositions::from_json(task.named_positions_json, task.files.named_positions.string());
  } catch (const DiagnosticError&) {
    report.scene = "none";
    return report;  // check_task_programs reports these
  }
  try {
    action::TaskMotionChecker checker(task.dir, positions, check_options(task));
    report.scene = checker.source();
    report.diagnostics = checker.check_positions(task.files.named_positions.string());
    MotionCheck check(task, checker, report);
    for (const task::Skill& skill : task.skills) check.skill(skill, positions);
    check.rest(positions);
  } catch (const DiagnosticError& e) {
    report.scene = "invalid";
    report.diagnostics.insert(report.diagnostics.end(), e.diagnostics().begin(), e.diagnostics().end());
  }
  return report;
}

std::string describe(const TaskMotionReport& report) {
  std::string out = report.diagnostics.empty() ? "all clear: " : std::to_string(report.diagnostics.size()) + " error(s): ";
  out += std::to_string(report.motions) + " motion(s) in " + std::to_string(report.runs) + " run(s) against " +
         (report.scene == "none" ? std::string("no collision scene (self collision and limits only)") : report.scene);
  if (std::isfinite(report.min_clearance)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", report.min_clearance);
    out.append(", least clearance ").append(buf).append(" m");
  }
  return out;
}

}  // namespace aura::host
