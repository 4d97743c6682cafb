// The .prog language's entry points: parse_program, load_program, the sibling-file
// resolver for call, and parameters from JSON.
#include "aura/action/program.hpp"

#include <algorithm>

#include "program_parser.hpp"

namespace aura::action {

using detail::Parser;
using detail::read_text;

std::optional<Eigen::Vector3d> direction_vector(std::string_view word) {
  if (word == "up") return Eigen::Vector3d::UnitZ();
  if (word == "down") return -Eigen::Vector3d::UnitZ();
  if (word == "forward") return Eigen::Vector3d::UnitX();
  if (word == "back") return -Eigen::Vector3d::UnitX();
  if (word == "left") return Eigen::Vector3d::UnitY();
  if (word == "right") return -Eigen::Vector3d::UnitY();
  return std::nullopt;
}

ProgramResolver sibling_file_resolver() {
  return [](const std::string& name, const std::string& caller_file)
             -> std::optional<std::pair<std::string, std::string>> {
    const std::filesystem::path file = std::filesystem::path(caller_file).parent_path() / (name + ".prog");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
    try {
      return std::make_pair(file.lexically_normal().string(), read_text(file));
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
}

ParseResult parse_program(std::string_view text, const std::string& file, const ParseOptions& options) {
  ParseResult result;
  Program program;
  program.file = file;
  program.name = std::filesystem::path(file).stem().string();
  program.steps.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1);
  Parser parser(options, result.diagnostics, program.steps);
  std::vector<std::string> call_stack{std::filesystem::path(file).lexically_normal().string()};
  parser.parse(text, file, program.name, options.parameters ? &*options.parameters : nullptr, call_stack);
  if (result.diagnostics.empty()) result.program = std::move(program);
  return result;
}

ParseResult load_program(const std::filesystem::path& file, const ParseOptions& options) {
  std::string text;
  try {
    text = read_text(file);
  } catch (const DiagnosticError& e) {
    ParseResult r;
    r.diagnostics = e.diagnostics();  // "a FIFO, expected a regular file", "N bytes, more than ..."
    return r;
  }
  return parse_program(text, file.string(), options);
}

std::map<std::string, std::string> parameters_from_json(const nlohmann::json& parameters) {
  std::map<std::string, std::string> out;
  if (!parameters.is_object()) return out;
  for (const auto& [key, value] : parameters.items())
    out[key] = value.is_string() ? value.get<std::string>() : value.dump();
  return out;
}

}  // namespace aura::action
