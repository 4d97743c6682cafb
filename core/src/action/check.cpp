#include "aura/action/check.hpp"

#include <fstream>
#include <set>

#include "aura/action/program.hpp"
#include "aura/action/task_motion_check.hpp"

namespace aura::action {

namespace {

std::string normal(const std::filesystem::path& p) {
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(p, ec);
  return (ec ? p : absolute).lexically_normal().string();
}

}  // namespace

std::vector<Diagnostic> check_program(const std::filesystem::path& task_dir,
                                      const std::filesystem::path& file) {
  std::vector<Diagnostic> out;
  NamedPositions positions;
  const std::filesystem::path positions_file = task_dir / "named_positions.json";
  try {
    positions = NamedPositions::load(positions_file);
  } catch (const DiagnosticError& e) {
    return e.diagnostics();
  }

  // The parameter sets skills run this program with; nullopt = a template check.
  std::vector<std::optional<std::map<std::string, std::string>>> runs;
  const std::filesystem::path skills_file = task_dir / "robot_skills.json";
  if (std::ifstream in(skills_file); in) {
    const nlohmann::json skills = nlohmann::json::parse(in, nullptr, false);
    if (skills.is_discarded()) {
      out.push_back(Diagnostic{skills_file.string(), "", 0, 0, "invalid JSON"});
      return out;
    }
    const nlohmann::json list = skills.is_object() ? skills.value("skills", nlohmann::json::array()) : nlohmann::json::array();
    for (const auto& skill : list) {
      if (!skill.is_object() || !skill.contains("program") || !skill["program"].is_string()) continue;
      if (normal(task_dir / skill["program"].get<std::string>()) != normal(file)) continue;
      const bool chosen_at_run_time = skill.contains("parameter_kinds") && skill["parameter_kinds"].is_object() &&
                                      !skill["parameter_kinds"].empty();
      if (chosen_at_run_time)
        runs.emplace_back(std::nullopt);
      else
        runs.emplace_back(parameters_from_json(skill.value("parameters", nlohmann::json::object())));
    }
  }
  if (runs.empty()) runs.emplace_back(std::nullopt);

  // Every motion of each parsed run against the task's collision scene (motion_check.hpp).
  std::optional<TaskMotionChecker> motions;
  try {
    motions.emplace(task_dir, positions);
  } catch (const DiagnosticError& e) {
    out.insert(out.end(), e.diagnostics().begin(), e.diagnostics().end());
  }
  std::set<std::string> seen;
  for (const auto& parameters : runs) {
    ParseOptions options;
    options.positions = &positions;
    options.parameters = parameters;
    ParseResult parsed = load_program(file, options);
    if (parsed.program && motions) parsed.diagnostics = motions->check(*parsed.program).diagnostics;
    for (Diagnostic& d : parsed.diagnostics)
      if (seen.insert(d.to_string()).second) out.push_back(std::move(d));
  }
  return out;
}

}  // namespace aura::action
