// Internal to aura_task: the task loader's one pass over a task folder. load_task()
// constructs a Loader and calls run(): each of the six files is read and schema-checked,
// then built into the Task by its own part -- load_dag.cpp, load_state.cpp,
// load_scene.cpp (scene and named positions), load_profile.cpp, load_skills.cpp -- and
// the cross-file checks run last. Every problem is collected as a Diagnostic; run() throws
// them all at once in a DiagnosticError, so a user sees every mistake in one run.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "aura/task/loader.hpp"
#include "aura/task/skill_resolver.hpp"
#include "documents.hpp"
#include "loader_support.hpp"

namespace aura::task::detail {

using json = nlohmann::json;

class Loader {
 public:
  Loader(const std::filesystem::path& dir, std::string profile, std::vector<std::string> overrides)
      : dir_(dir), profile_(std::move(profile)), overrides_(std::move(overrides)) {}

  Task run();

 private:
  // ---- reading -------------------------------------------------------------------------

  std::string display(const std::string& name) const { return (dir_ / name).string(); }

  // Reads and schema-checks one file; `schema` names the file kind (e.g. task_profile.json).
  std::optional<Document> read(const std::string& name, std::string_view schema, bool yaml = false);

  std::optional<Document> read(const char* name) { return read(name, name); }

  std::optional<Document> read_profile();

  void record_path(std::string_view file, const std::filesystem::path& absolute);

  void validate(const Document& document, std::string_view schema_file);

  void error(const Document& document, const std::string& pointer, std::string message);

  // ---- task_dag.json -------------------------------------------------------------------

  void build_dag(const Document& doc);
  std::map<std::string, std::string> read_phases(const Document& doc);
  void read_nodes(const Document& doc, const std::map<std::string, std::string>& phase_at,
                  std::map<std::string, std::size_t>& node_index, std::vector<std::size_t>& file_index);
  void check_dependencies(const Document& doc, const std::map<std::string, std::size_t>& node_index,
                          const std::vector<std::size_t>& file_index);

  void check_cycles(const Document& doc, const std::map<std::string, std::size_t>& index, const std::vector<std::size_t>& file_index);

  std::vector<std::string> node_ids() const;
  std::vector<std::string> phase_ids() const;

  // ---- state_schema.json ---------------------------------------------------------------

  void build_state(const Document& doc);

  static Value implicit_default(const Variable& variable);

  std::optional<Value> checked_default(const Document& doc, const std::string& at, const Variable& variable, const json& d);

  std::optional<Value> mismatch(const Document& doc, const std::string& at, const json& found, const std::string& expected);

  // ---- initial_scene.json --------------------------------------------------------------

  void build_scene(const Document& doc);

  // ---- named_positions.json ------------------------------------------------------------

  void build_positions(const Document& doc);

  // ---- task_profile --------------------------------------------------------------------

  // Binding needs every field: when the DAG, state schema or scene could not be read, only
  // the syntax is checked (the unreadable file is the one mistake to report).
  bool fields_known() const;
  // Likewise skill references: when robot_skills.json could not be read, the profile's
  // skill names are not checked against it (every one would be "unknown").
  bool skills_known() const;

  Expression parse_condition(const Document& doc, const std::string& at, const json& value, bool* ok = nullptr);

  void build_profile(const Document& doc);

  // Rules read fields and skills, so they are built after the scene, state and skills.
  void check_profile_references(const Document& doc);

  std::vector<std::string> skill_ids() const;

  // ---- robot_skills.json ---------------------------------------------------------------

  void build_skills(const Document& doc);

  static std::vector<std::string> template_ids(const std::map<std::string, const json*>& entries);

  Skill build_skill(const Document& doc, const SkillEntry& entry, const std::string& at);

  void check_executor(const Document& doc, const Skill& skill, const std::string& at);

  std::optional<std::string> parameter_value_problem(ParameterKind kind, const Value& value) const;

  // Returns false when any parameter is wrong (then checks that depend on the bound values
  // are skipped: one mistake, one message).
  bool check_parameters(const Document& doc, const Skill& skill, bool instance, const std::string& at);

  static std::vector<std::string> kind_names(const Skill& skill);

  std::map<std::string, std::string> token_bindings(const Skill& skill, bool is_template) const;

  static json substitute_json(const json& value, const std::map<std::string, std::string>& bindings);

  // Every {token} in the skill's conditions must be a declared parameter.
  void check_tokens(const Document& doc, const Skill& skill, const SkillEntry& entry, const std::string& at);

  static std::vector<std::string> parameter_names(const Skill& skill);

  // The program exists. Its text is checked by the .prog parser itself, with the named
  // positions and the skill's parameters, in aura-host --check (runtime/task_check.hpp:
  // the task area sits below the action area and cannot call it).
  void check_program(const Document& doc, const Skill& skill, const std::string& at);

  std::set<std::string> disabled_reported_;
  std::filesystem::path dir_;
  std::string profile_;
  std::vector<std::string> overrides_;  // --set key.path=value, applied before validation
  Task task_;
  std::vector<Diagnostic> diags_;
};

}  // namespace aura::task::detail
