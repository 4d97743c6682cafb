// load_task(): read the six files, validate each against its schema, build the Task and
// run the cross-file checks, collecting every diagnostic before throwing once
// (loader_impl.hpp says which part builds which file).
#include "loader_impl.hpp"

#include "aura/json/parse.hpp"
#include "aura/json/schema.hpp"
#include "aura/json/text_file.hpp"
#include "aura/task/overrides.hpp"
#include "owners_check.hpp"
#include "schemas.hpp"

namespace aura::task::detail {

Task Loader::run() {
  std::error_code ec;
  task_.dir = std::filesystem::absolute(dir_, ec);
  if (!std::filesystem::is_directory(dir_, ec)) {
    diags_.push_back(Diagnostic{dir_.string(), "", 0, 0, "found no task directory here, expected a folder with " +
                                                             std::string(kDagFile) + ", " + kProfileJson + ", ..."});
    throw DiagnosticError(diags_);
  }
  auto dag = read(kDagFile);
  auto state = read(kStateFile);
  auto scene = read(kSceneFile);
  auto skills = read(kSkillsFile);
  auto positions = read(kPositionsFile);
  auto profile = read_profile();

  if (dag) build_dag(*dag);
  if (state) build_state(*state);
  if (scene) build_scene(*scene);
  if (positions) build_positions(*positions);
  if (profile) build_profile(*profile);
  if (skills) build_skills(*skills);
  if (profile) check_profile_references(*profile);
  if (profile) detail::check_owners(task_, state ? &*state : nullptr, *profile, fields_known(), diags_);

  if (!diags_.empty()) throw DiagnosticError(diags_);
  return std::move(task_);
}

std::optional<Document> Loader::read(const std::string& name, std::string_view schema, bool yaml) {
  const std::filesystem::path path = dir_ / name;
  std::error_code ec;
  std::vector<Diagnostic> problems;
  const auto text = aura::json::read_text_file(path, problems);
  if (!text) {
    const std::string& why = problems.front().message;
    diags_.push_back(Diagnostic{display(name), "", 0, 0,
                                why.rfind("no such file", 0) == 0
                                    ? "found no such file, expected " + name + " in the task folder"
                                    : "found " + why + " (" + name + " of the task folder)"});
    return std::nullopt;
  }
  auto document = yaml ? detail::parse_yaml_document(*text, display(name), diags_)
                       : detail::parse_json_document(*text, display(name), diags_);
  if (!document) return std::nullopt;
  if (schema == kProfileJson && !overrides_.empty()) {
    apply_overrides(document->json, parse_overrides(overrides_, diags_), diags_);
  }
  validate(*document, schema);
  // Every task file is an object: with another root nothing in it can be built, and the
  // files that refer to it would only repeat the mistake as errors of their own (a DAG
  // with no nodes: every step a skill names "unknown"). The schema's message says it once.
  if (!document->json.is_object()) return std::nullopt;
  record_path(schema, std::filesystem::absolute(path, ec));
  return document;
}

std::optional<Document> Loader::read_profile() {
  const std::string base = profile_.empty() ? std::string("task_profile") : "profiles/" + profile_;
  const std::string json_name = base + ".json", yaml_name = base + ".yaml";
  const bool has_json = std::filesystem::exists(dir_ / json_name);
  const bool has_yaml = std::filesystem::exists(dir_ / yaml_name);
  if (has_json && has_yaml) {
    diags_.push_back(Diagnostic{display(yaml_name), "", 0, 0,
                                "found both " + json_name + " and " + yaml_name + ", expected exactly one profile"});
    return std::nullopt;
  }
  if (!has_json && !has_yaml && !profile_.empty()) {
    diags_.push_back(Diagnostic{display(json_name), "", 0, 0, "found no profile " + quote_text(profile_) + ", expected " +
                                                                   json_name + " or " + yaml_name + " in the task folder"});
    return std::nullopt;
  }
  if (has_yaml) return read(yaml_name, kProfileJson, true);
  return read(json_name, kProfileJson);
}

void Loader::record_path(std::string_view file, const std::filesystem::path& absolute) {
  if (file == kDagFile) task_.files.dag = absolute;
  else if (file == kStateFile) task_.files.state_schema = absolute;
  else if (file == kSceneFile) task_.files.scene = absolute;
  else if (file == kSkillsFile) task_.files.skills = absolute;
  else if (file == kPositionsFile) task_.files.named_positions = absolute;
  else task_.files.profile = absolute;
}

void Loader::validate(const Document& document, std::string_view schema_file) {
  const aura::json::Schema& compiled = detail::compiled_schema(schema_file);
  for (const auto& error : compiled.validate(document.json)) diags_.push_back(document.at(error.pointer, error.message));
}

void Loader::error(const Document& document, const std::string& pointer, std::string message) {
  diags_.push_back(document.at(pointer, std::move(message)));
}

}  // namespace aura::task::detail

namespace aura::task {

Task load_task(const std::filesystem::path& dir, const LoadOptions& options) { return detail::Loader(dir, options.profile, options.overrides).run(); }

Task load_task_from_read_task(std::string_view read_task_json) {
  const nlohmann::json j = aura::json::parse_text_or_throw(read_task_json, "read_task");
  if (!j.is_object() || !j.contains("task_dir") || !j["task_dir"].is_string())
    throw DiagnosticError({Diagnostic{"read_task", "/task_dir", 0, 0, "missing, expected the task folder"}});
  LoadOptions options;
  if (j.contains("overrides") && j["overrides"].is_array())
    for (const auto& o : j["overrides"])
      if (o.is_string()) options.overrides.push_back(o.get<std::string>());
  return load_task(j["task_dir"].get<std::string>(), options);
}

}  // namespace aura::task
