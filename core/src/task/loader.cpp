// load_task(): read the six files, validate each against its schema, build the Task and
// run the cross-file checks, collecting every diagnostic before throwing once.
#include "aura/task/loader.hpp"
#include "aura/task/overrides.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "aura/json/parse.hpp"
#include "aura/json/schema.hpp"
#include "documents.hpp"
#include "owners_check.hpp"
#include "schemas.hpp"

namespace aura::task {

using detail::child;
using detail::describe_json;
using detail::Document;
using nlohmann::json;

namespace {

constexpr const char* kDagFile = "task_dag.json";
constexpr const char* kStateFile = "state_schema.json";
constexpr const char* kSkillsFile = "robot_skills.json";
constexpr const char* kSceneFile = "initial_scene.json";
constexpr const char* kPositionsFile = "named_positions.json";
constexpr const char* kProfileJson = "task_profile.json";

const json* member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::string string_or(const json& object, const char* key, std::string fallback = {}) {
  const json* v = member(object, key);
  return v && v->is_string() ? v->get<std::string>() : fallback;
}

std::vector<std::string> strings_of(const json& object, const char* key) {
  std::vector<std::string> out;
  const json* v = member(object, key);
  if (!v || !v->is_array()) return out;
  for (const json& item : *v)
    if (item.is_string()) out.push_back(item.get<std::string>());
  return out;
}

std::optional<double> number_of(const json& object, const char* key) {
  const json* v = member(object, key);
  if (v && v->is_number()) return v->get<double>();
  return std::nullopt;
}

std::string quote_text(std::string_view text) { return json(std::string(text)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

std::string join(const std::vector<std::string>& items, std::size_t limit = 16) {
  std::string out;
  for (std::size_t i = 0; i < items.size() && i < limit; ++i) {
    if (i) out += ", ";
    out += items[i];
  }
  if (items.size() > limit) out += ", ... (" + std::to_string(items.size()) + " in all)";
  return out.empty() ? "(none)" : out;
}

std::optional<std::string> read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool is_name_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_name_char(char c) { return is_name_start(c) || (c >= '0' && c <= '9'); }

// The {name} parameter tokens of a text, in order (hand-written: std::regex recurses per
// character and is no place for untrusted, arbitrarily long input).
struct TokenAt {
  std::size_t begin = 0, end = 0;  // [begin, end) covers "{name}"
  std::string name;
};
std::vector<TokenAt> find_tokens(std::string_view text) {
  std::vector<TokenAt> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{' || i + 1 >= text.size() || !is_name_start(text[i + 1])) continue;
    std::size_t j = i + 1;
    while (j < text.size() && is_name_char(text[j])) ++j;
    if (j < text.size() && text[j] == '}') {
      out.push_back({i, j + 1, std::string(text.substr(i + 1, j - i - 1))});
      i = j;
    }
  }
  return out;
}

std::string substitute(const std::string& text, const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t last = 0;
  for (const TokenAt& token : find_tokens(text)) {
    out.append(text, last, token.begin - last);
    auto found = values.find(token.name);
    out += found == values.end() ? text.substr(token.begin, token.end - token.begin) : found->second;
    last = token.end;
  }
  out.append(text, last, std::string::npos);
  return out;
}

// A condition (map or expression string) parsed and bound against the task's fields; every
// problem goes to `out` at `at` (map form: at the key).
Expression parse_condition_of(const Document& doc, const Task& task, const std::string& at, const json& value,
                              std::vector<Diagnostic>& out, bool* ok = nullptr, bool bind = true) {
  if (ok) *ok = false;
  TaskFieldTypes types(task);
  if (!bind) {
    if (value.is_string()) {
      try {
        Expression::parse(value.get<std::string>());
      } catch (const ExpressionError& e) {
        Diagnostic d = doc.at(at, "invalid expression at column " + std::to_string(e.column()) + ": " + e.detail() + " in " +
                                      quote_text(value.get<std::string>()));
        if (!doc.yaml) d.column = e.column();
        out.push_back(std::move(d));
      }
    }
    return {};
  }
  if (value.is_object()) {
    std::vector<std::pair<std::string, Value>> terms;
    bool clean = true;
    for (const auto& [field, v] : value.items()) {
      auto scalar = value_from_json(v);
      if (!scalar) return {};  // the schema reported it
      Expression term = Expression::all_equal({{field, *scalar}});
      for (const ExpressionIssue& issue : term.bind(types)) {
        out.push_back(doc.at(child(at, field), issue.message));
        clean = false;
      }
      terms.emplace_back(field, *scalar);
    }
    Expression expression = Expression::all_equal(terms);
    expression.bind(types);
    if (ok) *ok = clean;
    return expression;
  }
  if (!value.is_string()) return {};
  const std::string text = value.get<std::string>();
  Expression expression;
  try {
    expression = Expression::parse(text);
  } catch (const ExpressionError& e) {
    Diagnostic d = doc.at(at, "invalid expression at column " + std::to_string(e.column()) + ": " + e.detail() + " in " +
                                  quote_text(text));
    if (!doc.yaml) d.column = e.column();
    out.push_back(std::move(d));
    return {};
  }
  const std::vector<ExpressionIssue> issues = expression.bind(types);
  for (const ExpressionIssue& issue : issues) {
    Diagnostic d = doc.at(at, "at column " + std::to_string(issue.column) + ": " + issue.message + " in " + quote_text(text));
    if (!doc.yaml) d.column = issue.column;
    out.push_back(std::move(d));
  }
  if (ok) *ok = issues.empty();
  return expression;
}

// Why `value` is not a valid argument of kind `kind` (nullopt = valid).
std::optional<std::string> parameter_problem(const Task& task_, ParameterKind kind, const Value& value) {
  const auto* s = std::get_if<std::string>(&value);
  switch (kind) {
    case ParameterKind::object:
      if (!s || !task_.scene.find_object(*s)) return "a scene object id";
      return std::nullopt;
    case ParameterKind::region:
      if (!s || !task_.scene.find_region(*s)) return "a region id";
      return std::nullopt;
    case ParameterKind::location: {
      const auto values = task_.scene.location_values();
      if (!s || std::find(values.begin(), values.end(), *s) == values.end()) return "a location (region id, agent id or unknown)";
      return std::nullopt;
    }
    case ParameterKind::string:
      if (!s) return "a string";
      return std::nullopt;
    case ParameterKind::number:
      if (type_of(value) != ValueType::number && type_of(value) != ValueType::integer) return "a number";
      return std::nullopt;
    case ParameterKind::integer:
      if (type_of(value) != ValueType::integer) return "an integer";
      return std::nullopt;
    case ParameterKind::boolean:
      if (type_of(value) != ValueType::boolean) return "a boolean";
      return std::nullopt;
  }
  return std::nullopt;
}

class Loader {
 public:
  Loader(const std::filesystem::path& dir, std::string profile, std::vector<std::string> overrides)
      : dir_(dir), profile_(std::move(profile)), overrides_(std::move(overrides)) {}

  Task run() {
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

 private:
  // ---- reading -------------------------------------------------------------------------

  std::string display(const std::string& name) const { return (dir_ / name).string(); }

  // Reads and schema-checks one file; `schema` names the file kind (e.g. task_profile.json).
  std::optional<Document> read(const std::string& name, std::string_view schema, bool yaml = false) {
    const std::filesystem::path path = dir_ / name;
    std::error_code ec;
    auto text = std::filesystem::is_regular_file(path, ec) ? read_text(path) : std::nullopt;
    if (!text) {
      diags_.push_back(Diagnostic{display(name), "", 0, 0, "found no such file, expected " + name + " in the task folder"});
      return std::nullopt;
    }
    auto document = yaml ? detail::parse_yaml_document(*text, display(name), diags_)
                         : detail::parse_json_document(*text, display(name), diags_);
    if (!document) return std::nullopt;
    if (schema == kProfileJson && !overrides_.empty()) {
      apply_overrides(document->json, parse_overrides(overrides_, diags_), diags_);
    }
    validate(*document, schema);
    record_path(schema, std::filesystem::absolute(path, ec));
    return document;
  }

  std::optional<Document> read(const char* name) { return read(name, name); }

  std::optional<Document> read_profile() {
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

  void record_path(std::string_view file, const std::filesystem::path& absolute) {
    if (file == kDagFile) task_.files.dag = absolute;
    else if (file == kStateFile) task_.files.state_schema = absolute;
    else if (file == kSceneFile) task_.files.scene = absolute;
    else if (file == kSkillsFile) task_.files.skills = absolute;
    else if (file == kPositionsFile) task_.files.named_positions = absolute;
    else task_.files.profile = absolute;
  }

  void validate(const Document& document, std::string_view schema_file) {
    const aura::json::Schema& compiled = detail::compiled_schema(schema_file);
    for (const auto& error : compiled.validate(document.json)) diags_.push_back(document.at(error.pointer, error.message));
  }

  void error(const Document& document, const std::string& pointer, std::string message) {
    diags_.push_back(document.at(pointer, std::move(message)));
  }

  // ---- task_dag.json -------------------------------------------------------------------

  void build_dag(const Document& doc) {
    const json& j = doc.json;
    Dag& dag = task_.dag;
    dag.task = string_or(j, "task");
    dag.description = string_or(j, "description");
    dag.start = string_or(j, "start");
    dag.terminal = strings_of(j, "terminal");
    task_.name = dag.task;
    task_.dag_json = j;

    std::map<std::string, std::string> phase_at;  // id -> pointer
    if (const json* phases = member(j, "phases"); phases && phases->is_array()) {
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

    std::map<std::string, std::size_t> node_index;
    std::vector<std::size_t> file_index;  // dag.nodes[k] came from /nodes/file_index[k]
    const json* nodes = member(j, "nodes");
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
    if (dag.nodes.empty()) return;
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
      } else if (const Node& start = dag.nodes[node_index[dag.start]]; !start.depends_on.empty()) {
        error(doc, child(child("/nodes", file_index[node_index[dag.start]]), "depends_on"),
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
    check_cycles(doc, node_index, file_index);
  }

  void check_cycles(const Document& doc, const std::map<std::string, std::size_t>& index,
                    const std::vector<std::size_t>& file_index) {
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

  std::vector<std::string> node_ids() const {
    std::vector<std::string> out;
    for (const Node& node : task_.dag.nodes) out.push_back(node.id);
    return out;
  }
  std::vector<std::string> phase_ids() const {
    std::vector<std::string> out;
    for (const Phase& phase : task_.dag.phases) out.push_back(phase.id);
    return out;
  }

  // ---- state_schema.json ---------------------------------------------------------------

  void build_state(const Document& doc) {
    task_.state_schema_json = doc.json;
    const json* variables = member(doc.json, "variables");
    if (!variables || !variables->is_object()) return;
    for (const auto& [name, v] : variables->items()) {
      if (!v.is_object()) continue;
      const std::string at = child("/variables", name);
      Variable variable;
      variable.name = name;
      variable.description = string_or(v, "description");
      const std::string type = string_or(v, "type");
      if (type == "boolean") variable.type = VariableType::boolean;
      else if (type == "integer") variable.type = VariableType::integer;
      else if (type == "number") variable.type = VariableType::number;
      else if (type == "string") variable.type = VariableType::string;
      else if (type == "enum") variable.type = VariableType::enumeration;
      else continue;  // the schema reported it
      variable.values = strings_of(v, "values");
      variable.owners = strings_of(v, "owners");
      variable.minimum = number_of(v, "minimum");
      variable.maximum = number_of(v, "maximum");
      const bool numeric = variable.type == VariableType::integer || variable.type == VariableType::number;

      if (variable.type == VariableType::enumeration && !member(v, "values"))
        error(doc, at, "missing \"values\", expected the list of allowed values for an enum variable");
      if (variable.type != VariableType::enumeration && member(v, "values"))
        error(doc, child(at, "values"), "found \"values\" on a " + type + " variable, expected it only with \"type\": \"enum\"");
      if (!numeric) {
        if (member(v, "minimum")) error(doc, child(at, "minimum"), "found \"minimum\" on a " + type + " variable, expected it only on integer or number");
        if (member(v, "maximum")) error(doc, child(at, "maximum"), "found \"maximum\" on a " + type + " variable, expected it only on integer or number");
      }
      if (variable.minimum && variable.maximum && *variable.minimum > *variable.maximum)
        error(doc, child(at, "maximum"), "found maximum " + format_value(Value(*variable.maximum)) + " below minimum " +
                                             format_value(Value(*variable.minimum)) + ", expected minimum <= maximum");

      variable.default_value = implicit_default(variable);
      if (const json* d = member(v, "default")) {
        if (auto value = checked_default(doc, child(at, "default"), variable, *d)) variable.default_value = *value;
      }
      task_.state.variables.push_back(std::move(variable));
    }
  }

  static Value implicit_default(const Variable& variable) {
    switch (variable.type) {
      case VariableType::boolean: return false;
      case VariableType::integer: return static_cast<std::int64_t>(variable.minimum ? std::ceil(*variable.minimum) : 0.0);
      case VariableType::number: return variable.minimum ? *variable.minimum : 0.0;
      case VariableType::string: return std::string();
      case VariableType::enumeration: return variable.values.empty() ? std::string() : variable.values.front();
    }
    return false;
  }

  std::optional<Value> checked_default(const Document& doc, const std::string& at, const Variable& variable, const json& d) {
    auto value = value_from_json(d);
    if (!value) return std::nullopt;  // the schema reported it
    const char* expected = to_string(variable.type);
    switch (variable.type) {
      case VariableType::boolean:
        if (!d.is_boolean()) return mismatch(doc, at, d, "a boolean (the variable is boolean)");
        return value;
      case VariableType::integer:
        if (!d.is_number_integer()) return mismatch(doc, at, d, "an integer (the variable is integer)");
        break;
      case VariableType::number:
        if (!d.is_number()) return mismatch(doc, at, d, "a number (the variable is number)");
        value = Value(d.get<double>());
        break;
      case VariableType::string:
        if (!d.is_string()) return mismatch(doc, at, d, "a string (the variable is string)");
        return value;
      case VariableType::enumeration: {
        if (!d.is_string()) return mismatch(doc, at, d, std::string("one of ") + join(variable.values));
        const std::string s = d.get<std::string>();
        if (!variable.values.empty() && std::find(variable.values.begin(), variable.values.end(), s) == variable.values.end())
          return mismatch(doc, at, d, "one of the variable's values: " + join(variable.values));
        return value;
      }
    }
    (void)expected;
    const double n = d.get<double>();
    if ((variable.minimum && n < *variable.minimum) || (variable.maximum && n > *variable.maximum))
      return mismatch(doc, at, d, "a value within [" + (variable.minimum ? format_value(Value(*variable.minimum)) : "-inf") + ", " +
                                      (variable.maximum ? format_value(Value(*variable.maximum)) : "inf") + "]");
    return value;
  }

  std::optional<Value> mismatch(const Document& doc, const std::string& at, const json& found, const std::string& expected) {
    error(doc, at, "found " + describe_json(found) + ", expected " + expected);
    return std::nullopt;
  }

  // ---- initial_scene.json --------------------------------------------------------------

  void build_scene(const Document& doc) {
    task_.scene_json = doc.json;
    Scene& scene = task_.scene;
    std::map<std::string, std::string> id_at;  // every id in the scene -> pointer
    auto claim = [&](const std::string& id, const std::string& at) {
      if (id == "unknown" || id == "steps" || id == "none") {
        error(doc, at, "found the reserved id " + quote_text(id) + ", expected another name (unknown, none and steps are reserved)");
        return false;
      }
      auto [it, fresh] = id_at.emplace(id, at);
      if (!fresh) error(doc, at, "found the id " + quote_text(id) + " again (first at " + it->second +
                                     "), expected ids unique across regions, objects and agents");
      return fresh;
    };
    auto each = [&](const char* key, auto&& build) {
      const json* items = member(doc.json, key);
      if (!items || !items->is_array()) return;
      for (std::size_t i = 0; i < items->size(); ++i)
        if ((*items)[i].is_object()) build((*items)[i], child(std::string("/") + key, i));
    };
    each("regions", [&](const json& r, const std::string& at) {
      Region region{string_or(r, "id"), string_or(r, "kind"), string_or(r, "description"), json::object()};
      for (const auto& [k, v] : r.items())
        if (k.rfind("x-", 0) == 0) region.extensions[k] = v;
      if (!region.id.empty() && claim(region.id, child(at, "id"))) scene.regions.push_back(std::move(region));
    });
    each("agents", [&](const json& a, const std::string& at) {
      Agent agent;
      agent.id = string_or(a, "id");
      agent.kind = string_or(a, "kind") == "robot" ? AgentKind::robot : AgentKind::human;
      agent.description = string_or(a, "description");
      agent.status = string_or(a, "status");
      if (agent.kind == AgentKind::robot && agent.status.empty()) agent.status = "idle";
      if (agent.kind == AgentKind::human && member(a, "status"))
        error(doc, child(at, "status"), "found \"status\" on a human agent, expected it only on robot agents");
      if (!agent.id.empty() && claim(agent.id, child(at, "id"))) scene.agents.push_back(std::move(agent));
    });
    std::vector<std::pair<std::string, std::string>> locations;  // object location -> pointer
    each("objects", [&](const json& o, const std::string& at) {
      Object object;
      object.id = string_or(o, "id");
      object.object_class = string_or(o, "class");
      object.description = string_or(o, "description");
      object.location = string_or(o, "location");
      if (const json* attributes = member(o, "attributes"); attributes && attributes->is_object()) {
        for (const auto& [name, value] : attributes->items()) {
          if (name == "location" || name == "status") {
            error(doc, child(child(at, "attributes"), name), "found the attribute " + quote_text(name) +
                                                                 ", expected another name (location is the object's own field)");
            continue;
          }
          if (auto v = value_from_json(value)) object.attributes.emplace(name, *v);
        }
      }
      for (const auto& [k, v] : o.items())
        if (k.rfind("x-", 0) == 0) object.extensions[k] = v;
      locations.emplace_back(object.location, child(at, "location"));
      if (!object.id.empty() && claim(object.id, child(at, "id"))) scene.objects.push_back(std::move(object));
    });
    const std::vector<std::string> location_values = scene.location_values();
    for (const auto& [location, at] : locations)
      if (!location.empty() && std::find(location_values.begin(), location_values.end(), location) == location_values.end())
        error(doc, at, "found the location " + quote_text(location) + ", expected a region id, an agent id or \"unknown\": " +
                           join(location_values));
    for (const Object& object : scene.objects) {
      auto it = object.attributes.find("held_by");
      if (it == object.attributes.end()) continue;
      const auto* holder = std::get_if<std::string>(&it->second);
      if (!holder || (*holder != "none" && !scene.find_agent(*holder)))
        error(doc, child(child(id_at[object.id].substr(0, id_at[object.id].rfind('/')), "attributes"), "held_by"),
              "found " + describe_value(it->second) + ", expected an agent id or \"none\"");
    }
    each("relations", [&](const json& r, const std::string& at) {
      Relation relation{string_or(r, "subject"), string_or(r, "relation"), string_or(r, "object")};
      for (const char* key : {"subject", "object"}) {
        const std::string id = key[0] == 's' ? relation.subject : relation.object;
        if (!id.empty() && !id_at.count(id))
          error(doc, child(at, key), "found " + quote_text(id) + ", expected a region, object or agent id");
      }
      scene.relations.push_back(std::move(relation));
    });
    const bool has_robot = std::any_of(scene.agents.begin(), scene.agents.end(), [](const Agent& a) { return a.kind == AgentKind::robot; });
    if (!has_robot && member(doc.json, "agents"))
      error(doc, "/agents", "found no agent of kind \"robot\", expected one (skills run on it; its status is robot.status)");
  }

  // ---- named_positions.json ------------------------------------------------------------

  void build_positions(const Document& doc) {
    task_.named_positions_json = doc.json;
    const json* positions = member(doc.json, "positions");
    if (!positions || !positions->is_object()) return;
    for (const auto& [name, p] : positions->items()) {
      if (!p.is_object()) continue;
      const std::string at = child("/positions", name);
      NamedPosition position;
      position.name = name;
      position.description = string_or(p, "description");
      if (const json* joints = member(p, "joints"); joints && joints->is_array() && joints->size() == 6) {
        std::array<double, 6> values{};
        bool ok = true;
        for (std::size_t i = 0; i < 6; ++i) {
          if (!(*joints)[i].is_number()) ok = false;
          else values[i] = (*joints)[i].get<double>();
        }
        if (ok) position.joints = values;
      }
      if (const json* pose = member(p, "pose"); pose && pose->is_object()) {
        const json* xyz = member(*pose, "position");
        const json* q = member(*pose, "orientation");
        if (xyz && q && xyz->is_array() && q->is_array() && xyz->size() == 3 && q->size() == 4) {
          Pose value;
          bool ok = true;
          for (std::size_t i = 0; i < 3; ++i) ok = ok && (*xyz)[i].is_number();
          for (std::size_t i = 0; i < 4; ++i) ok = ok && (*q)[i].is_number();
          if (ok) {
            for (std::size_t i = 0; i < 3; ++i) value.position[i] = (*xyz)[i].get<double>();
            double norm = 0;
            for (std::size_t i = 0; i < 4; ++i) {
              value.orientation[i] = (*q)[i].get<double>();
              norm += value.orientation[i] * value.orientation[i];
            }
            norm = std::sqrt(norm);
            if (std::abs(norm - 1.0) > 1e-3)
              error(doc, child(child(at, "pose"), "orientation"),
                    "found a quaternion of norm " + format_value(Value(norm)) + ", expected a unit quaternion [w, x, y, z]");
            else position.pose = value;
          }
        }
      }
      if (!member(p, "joints") && !member(p, "pose"))
        error(doc, at, "found neither \"joints\" nor \"pose\", expected at least one of them");
      task_.named_positions.emplace(name, std::move(position));
    }
  }

  // ---- task_profile --------------------------------------------------------------------

  // Binding needs every field: when the DAG, state schema or scene could not be read, only
  // the syntax is checked (the unreadable file is the one mistake to report).
  bool fields_known() const {
    return !task_.files.dag.empty() && !task_.files.state_schema.empty() && !task_.files.scene.empty();
  }

  Expression parse_condition(const Document& doc, const std::string& at, const json& value, bool* ok = nullptr) {
    return parse_condition_of(doc, task_, at, value, diags_, ok, fields_known());
  }

  void build_profile(const Document& doc) {
    task_.profile_json = doc.json;
    Profile& profile = task_.profile;
    const json& j = doc.json;
    profile.name = string_or(j, "name");
    profile.description = string_or(j, "description");
    profile.sop = string_or(j, "sop");
    if (const json* intent = member(j, "intent")) {
      if (auto threshold = number_of(*intent, "confidence_threshold")) profile.intent.confidence_threshold = *threshold;
    }
    if (const json* workflow = member(j, "workflow_config"); workflow && workflow->is_object()) {
      std::vector<Diagnostic> parsed;
      profile.workflow = aura::plugin::parse_workflow_config(*workflow, doc.file, "/workflow_config", parsed);
      for (const Diagnostic& d : parsed) diags_.push_back(doc.at(d.pointer, d.message));
    }
    if (const json* endpoints = member(j, "model_endpoints"); endpoints && endpoints->is_object()) {
      for (const auto& [name, e] : endpoints->items()) {
        if (!e.is_object()) continue;
        ModelEndpoint endpoint;
        endpoint.name = name;
        endpoint.base_url = string_or(e, "base_url");
        endpoint.model = string_or(e, "model");
        endpoint.api_key_env = string_or(e, "api_key_env");
        endpoint.timeout_s = number_of(e, "timeout_s").value_or(endpoint.timeout_s);
        if (const json* r = member(e, "max_retries"); r && r->is_number_integer()) endpoint.max_retries = r->get<int>();
        endpoint.temperature = number_of(e, "temperature").value_or(endpoint.temperature);
        if (const json* m = member(e, "max_tokens"); m && m->is_number_integer()) endpoint.max_tokens = m->get<int>();
        profile.model_endpoints.emplace(name, std::move(endpoint));
      }
    }
    if (const json* mapping = member(j, "action_mapping"); mapping && mapping->is_object())
      for (const auto& [action, skill] : mapping->items())
        if (skill.is_string()) profile.action_mapping.emplace(action, skill.get<std::string>());
    if (const json* owners = member(j, "field_owners"); owners && owners->is_object())
      for (const auto& [field, names] : owners->items()) {
        std::vector<std::string> list;
        if (names.is_array())
          for (const json& name : names)
            if (name.is_string()) list.push_back(name.get<std::string>());
        profile.field_owners.emplace(field, std::move(list));
      }
  }

  // Rules read fields and skills, so they are built after the scene, state and skills.
  void check_profile_references(const Document& doc) {
    Profile& profile = task_.profile;
    const json& j = doc.json;
    std::map<std::string, std::string> rule_at;
    auto claim = [&](const std::string& id, const std::string& at) {
      auto [it, fresh] = rule_at.emplace(id, at);
      if (!fresh) error(doc, at, "found the rule id " + quote_text(id) + " again (first at " + it->second + "), expected unique rule ids");
    };
    if (const json* rules = member(j, "safety_rules"); rules && rules->is_array()) {
      for (std::size_t i = 0; i < rules->size(); ++i) {
        const json& r = (*rules)[i];
        if (!r.is_object()) continue;
        const std::string at = child("/safety_rules", i);
        SafetyRule rule;
        rule.id = string_or(r, "id");
        rule.message = string_or(r, "message");
        rule.decision = string_or(r, "decision", "ABORT");
        claim(rule.id, child(at, "id"));
        if (const json* c = member(r, "condition")) rule.condition = parse_condition(doc, child(at, "condition"), *c);
        profile.safety_rules.push_back(std::move(rule));
      }
    }
    if (const json* rules = member(j, "reactive_rules"); rules && rules->is_array()) {
      for (std::size_t i = 0; i < rules->size(); ++i) {
        const json& r = (*rules)[i];
        if (!r.is_object()) continue;
        const std::string at = child("/reactive_rules", i);
        ReactiveRule rule;
        rule.id = string_or(r, "id");
        claim(rule.id, child(at, "id"));
        const std::string on = string_or(r, "on");
        rule.on = on == "gesture" ? ReactiveRule::Trigger::gesture
                  : on == "utterance" ? ReactiveRule::Trigger::utterance
                  : on == "timer" ? ReactiveRule::Trigger::timer
                                  : ReactiveRule::Trigger::event;
        rule.match = string_or(r, "match");
        rule.every_s = number_of(r, "every_s");
        rule.after_s = number_of(r, "after_s");
        rule.decision = string_or(r, "decision");
        rule.message = string_or(r, "message");
        if (const json* s = member(r, "skill"); s && s->is_string()) rule.skill = s->get<std::string>();
        if (const json* p = member(r, "parameters"); p && p->is_object())
          for (const auto& [k, v] : p->items())
            if (auto value = value_from_json(v)) rule.parameters.emplace(k, *value);
        if (const json* c = member(r, "condition")) rule.condition = parse_condition(doc, child(at, "condition"), *c);
        if (on == "timer" && !rule.every_s && !rule.after_s)
          error(doc, at, "found a timer rule without \"every_s\" or \"after_s\", expected one of them");
        if (on != "timer" && !on.empty() && rule.match.empty())
          error(doc, at, "found an " + on + " rule without \"match\", expected the " + on + " it reacts to");
        if (rule.decision == "EXECUTE_ACTION") {
          if (!rule.skill) error(doc, at, "found EXECUTE_ACTION without \"skill\", expected the skill id to run");
          else if (!task_.find_skill(*rule.skill))
            error(doc, child(at, "skill"), "found the skill " + quote_text(*rule.skill) + ", expected a skill id: " + join(skill_ids()));
        } else if (rule.skill) {
          error(doc, child(at, "skill"), "found \"skill\" with decision " + rule.decision + ", expected it only with EXECUTE_ACTION");
        }
        if ((rule.decision == "SPEAK" || rule.decision == "ASK_HUMAN") && rule.message.empty())
          error(doc, at, "found " + rule.decision + " without \"message\", expected the text to say");
        profile.reactive_rules.push_back(std::move(rule));
      }
    }
    if (const json* goal = member(j, "goal"); goal && goal->is_object()) {
      Goal parsed;
      parsed.description = string_or(*goal, "description");
      if (const json* achieved = member(*goal, "achieved")) parsed.achieved = parse_condition(doc, "/goal/achieved", *achieved);
      profile.goal = std::move(parsed);
    }
    if (const json* mapping = member(j, "action_mapping"); mapping && mapping->is_object())
      for (const auto& [action, skill] : mapping->items())
        if (skill.is_string() && !task_.find_skill(skill.get<std::string>()))
          error(doc, child("/action_mapping", action),
                "found the skill " + quote_text(skill.get<std::string>()) + ", expected a skill id: " + join(skill_ids()));
    if (const auto& engine = profile.workflow.decision_engine;
        engine && engine->enabled && engine->mode != "bt-only" && profile.model_endpoints.empty())
      error(doc, "/workflow_config/decision_engine",
            "found mode " + quote_text(engine->mode) + " without any model_endpoints, expected a \"default\" endpoint or mode \"bt-only\"");
  }

  std::vector<std::string> skill_ids() const {
    std::vector<std::string> out;
    for (const Skill& skill : task_.skills) out.push_back(skill.id);
    return out;
  }

  // ---- robot_skills.json ---------------------------------------------------------------

  struct PendingSkill {
    const json* entry;
    std::string at;
  };

  void build_skills(const Document& doc) {
    task_.skills_json = doc.json;
    const json* skills = member(doc.json, "skills");
    if (!skills || !skills->is_array()) return;
    std::map<std::string, std::string> skill_at;
    std::map<std::string, const json*> entries;
    for (std::size_t i = 0; i < skills->size(); ++i) {
      const json& s = (*skills)[i];
      const std::string id = string_or(s, "id");
      if (!s.is_object() || id.empty()) continue;
      const std::string at = child("/skills", i);
      if (!skill_at.emplace(id, at).second) {
        error(doc, child(at, "id"), "found the skill id " + quote_text(id) + " again (first at " + skill_at[id] + "), expected unique skill ids");
        continue;
      }
      entries.emplace(id, &s);
    }
    for (std::size_t i = 0; i < skills->size(); ++i) {
      const json& s = (*skills)[i];
      const std::string id = string_or(s, "id");
      const std::string at = child("/skills", i);
      if (!s.is_object() || id.empty() || skill_at[id] != at) continue;
      const json* base = nullptr;
      if (const json* of = member(s, "instance_of"); of && of->is_string()) {
        auto it = entries.find(of->get<std::string>());
        if (it == entries.end()) {
          error(doc, child(at, "instance_of"), "found " + quote_text(of->get<std::string>()) + ", expected the id of a template skill: " +
                                                   join(template_ids(entries)));
          continue;
        }
        if (member(*it->second, "instance_of")) {
          error(doc, child(at, "instance_of"), "found " + quote_text(it->first) + ", which is itself an instance, expected a template skill");
          continue;
        }
        if (it->first == id) {
          error(doc, child(at, "instance_of"), "found the skill naming itself, expected a template skill");
          continue;
        }
        base = it->second;
      }
      task_.skills.push_back(build_skill(doc, s, base, at));
    }
  }

  static std::vector<std::string> template_ids(const std::map<std::string, const json*>& entries) {
    std::vector<std::string> out;
    for (const auto& [id, entry] : entries)
      if (member(*entry, "parameter_kinds")) out.push_back(id);
    return out;
  }

  // A field of the skill, inherited from the template when the instance does not set it.
  static const json* field(const json& skill, const json* base, const char* key) {
    if (const json* own = member(skill, key)) return own;
    return base ? member(*base, key) : nullptr;
  }

  Skill build_skill(const Document& doc, const json& s, const json* base, const std::string& at) {
    Skill skill;
    skill.id = string_or(s, "id");
    skill.definition = s;
    auto text = [&](const char* key) {
      const json* v = field(s, base, key);
      return v && v->is_string() ? v->get<std::string>() : std::string();
    };
    skill.category = text("category");
    skill.description = text("description");
    skill.executor = text("executor");
    if (const json* p = field(s, base, "program"); p && p->is_string()) skill.program = p->get<std::string>();
    if (base) skill.instance_of = string_or(s, "instance_of");
    if (const json* d = field(s, base, "estimated_duration_s"); d && d->is_number()) skill.estimated_duration_s = d->get<double>();
    if (const json* b = field(s, base, "interruptible"); b && b->is_boolean()) skill.interruptible = b->get<bool>();
    skill.trigger_after_steps = strings_of(s, "trigger_after_steps");
    if (const json* p = member(s, "parameters"); p && p->is_object())
      for (const auto& [k, v] : p->items())
        if (auto value = value_from_json(v)) skill.parameters.emplace(k, *value);
    if (const json* k = field(s, base, "parameter_kinds"); k && k->is_object())
      for (const auto& [name, kind] : k->items()) {
        const std::string text_kind = kind.is_string() ? kind.get<std::string>() : std::string();
        static const std::map<std::string, ParameterKind> kinds = {
            {"object", ParameterKind::object},   {"region", ParameterKind::region}, {"location", ParameterKind::location},
            {"string", ParameterKind::string},   {"number", ParameterKind::number}, {"integer", ParameterKind::integer},
            {"boolean", ParameterKind::boolean}};
        if (auto it = kinds.find(text_kind); it != kinds.end()) skill.parameter_kinds.emplace(name, it->second);
      }

    if (skill.category.empty() && !member(s, "category"))
      error(doc, at, "missing required field \"category\" (transport, process, cleaning, motion, gripper or utility)");
    if (!member(s, "executor") && !base) error(doc, at, "missing required field \"executor\", expected a skill_executors name from workflow_config");
    if (base && member(s, "parameter_kinds"))
      error(doc, child(at, "parameter_kinds"), "found \"parameter_kinds\" on an instance, expected them only on the template " +
                                                    quote_text(*skill.instance_of));

    check_executor(doc, skill, member(s, "executor") ? child(at, "executor") : child(at, "instance_of"));
    for (std::size_t i = 0; i < skill.trigger_after_steps.size(); ++i)
      if (!task_.dag.nodes.empty() && !task_.dag.find(skill.trigger_after_steps[i]))
        error(doc, child(child(at, "trigger_after_steps"), i),
              "found " + quote_text(skill.trigger_after_steps[i]) + ", expected a DAG node id: " + join(node_ids()));
    if (!check_parameters(doc, skill, base != nullptr, at)) return skill;

    // {param} tokens: an instance binds them; a template is checked with each parameter's
    // representative value, and its stored conditions stay empty (instantiated per call).
    const bool is_template = !base && !skill.parameter_kinds.empty();
    const std::map<std::string, std::string> bindings = token_bindings(skill, is_template);
    auto condition_of = [&](const char* key, std::string& where) -> std::optional<json> {
      const json* v = member(s, key);
      where = child(at, key);
      if (!v && base) {
        v = member(*base, key);
        where = child(at, "instance_of");
      }
      if (!v) return std::nullopt;
      return substitute_json(*v, bindings);
    };
    check_tokens(doc, skill, s, base, at);

    std::string where;
    if (auto pre = condition_of("preconditions", where)) {
      Expression expression = parse_condition(doc, where, *pre);
      if (!is_template) skill.preconditions = std::move(expression);
    }
    if (auto eff = condition_of("effects", where)) {
      bool ok = false;
      Expression expression = parse_condition(doc, where, *eff, &ok);
      if (ok) {
        auto assignments = expression.as_assignments();
        if (!assignments)
          error(doc, where, "found " + quote_text(expression.text()) + ", expected effects as field == value terms joined by and");
        else if (!is_template)
          for (auto& [f, v] : *assignments) skill.effects.push_back({f, v});
      }
    }
    check_program(doc, skill, at);
    return skill;
  }

  void check_executor(const Document& doc, const Skill& skill, const std::string& at) {
    if (skill.executor.empty() || task_.files.profile.empty()) return;
    const auto& executors = task_.profile.workflow.skill_executors;
    std::vector<std::string> names;
    for (const auto& use : executors) {
      if (use.name == skill.executor) {
        if (!use.enabled && disabled_reported_.insert(use.name).second)
          error(doc, at, "found the executor " + quote_text(skill.executor) + ", which is disabled in workflow_config (" +
                             use.pointer + "), expected an enabled skill executor (reported once for every skill using it)");
        return;
      }
      names.push_back(use.name);
    }
    error(doc, at, "found the executor " + quote_text(skill.executor) +
                       ", expected a skill_executors name from the profile's workflow_config: " + join(names));
  }

  std::optional<std::string> parameter_value_problem(ParameterKind kind, const Value& value) const {
    return parameter_problem(task_, kind, value);
  }

  // Returns false when any parameter is wrong (then checks that depend on the bound values
  // are skipped: one mistake, one message).
  bool check_parameters(const Document& doc, const Skill& skill, bool instance, const std::string& at) {
    const std::size_t before = diags_.size();
    for (const auto& [name, value] : skill.parameters) {
      auto kind = skill.parameter_kinds.find(name);
      if (kind == skill.parameter_kinds.end()) {
        if (instance)
          error(doc, child(child(at, "parameters"), name), "found the parameter " + quote_text(name) + ", expected one that the template " +
                                                               quote_text(*skill.instance_of) + " declares: " + join(kind_names(skill)));
        continue;
      }
      if (auto problem = parameter_value_problem(kind->second, value))
        error(doc, child(child(at, "parameters"), name), "found " + describe_value(value) + " for the " +
                                                             to_string(kind->second) + " parameter " + quote_text(name) + ", expected " + *problem);
    }
    if (instance)
      for (const auto& [name, kind] : skill.parameter_kinds)
        if (!skill.parameters.count(name))
          error(doc, child(at, "parameters"), "missing the parameter " + quote_text(name) + ", expected a " + to_string(kind) +
                                                  " for the template " + quote_text(*skill.instance_of));
    return diags_.size() == before;
  }

  static std::vector<std::string> kind_names(const Skill& skill) {
    std::vector<std::string> out;
    for (const auto& [name, kind] : skill.parameter_kinds) out.push_back(name);
    return out;
  }

  std::map<std::string, std::string> token_bindings(const Skill& skill, bool is_template) const {
    std::map<std::string, std::string> out;
    for (const auto& [name, value] : skill.parameters) out.emplace(name, format_value(value));
    if (!is_template) return out;
    for (const auto& [name, kind] : skill.parameter_kinds) {
      if (out.count(name)) continue;
      std::string representative = "x";
      if ((kind == ParameterKind::object) && !task_.scene.objects.empty()) representative = task_.scene.objects.front().id;
      else if ((kind == ParameterKind::region || kind == ParameterKind::location) && !task_.scene.regions.empty())
        representative = task_.scene.regions.front().id;
      else if (kind == ParameterKind::number || kind == ParameterKind::integer) representative = "0";
      else if (kind == ParameterKind::boolean) representative = "true";
      out.emplace(name, representative);
    }
    return out;
  }

  static json substitute_json(const json& value, const std::map<std::string, std::string>& bindings) {
    if (value.is_string()) return substitute(value.get<std::string>(), bindings);
    if (!value.is_object()) return value;
    json out = json::object();
    for (const auto& [k, v] : value.items()) out[substitute(k, bindings)] = v.is_string() ? json(substitute(v.get<std::string>(), bindings)) : v;
    return out;
  }

  // Every {token} in the skill's conditions must be a declared parameter.
  void check_tokens(const Document& doc, const Skill& skill, const json& s, const json* base, const std::string& at) {
    auto scan = [&](const json& value, const std::string& where) {
      std::vector<std::string> texts;
      if (value.is_string()) texts.push_back(value.get<std::string>());
      if (value.is_object())
        for (const auto& [k, v] : value.items()) {
          texts.push_back(k);
          if (v.is_string()) texts.push_back(v.get<std::string>());
        }
      for (const std::string& text : texts)
        for (const TokenAt& token : find_tokens(text))
          if (!skill.parameters.count(token.name) && !skill.parameter_kinds.count(token.name))
            error(doc, where, "found the token {" + token.name + "}, expected a parameter of the skill: " + join(parameter_names(skill)));
    };
    for (const char* key : {"preconditions", "effects"}) {
      if (const json* own = member(s, key)) scan(*own, child(at, key));
      else if (base && member(*base, key)) scan(*member(*base, key), child(at, "instance_of"));
    }
  }

  static std::vector<std::string> parameter_names(const Skill& skill) {
    std::set<std::string> names;
    for (const auto& [name, value] : skill.parameters) names.insert(name);
    for (const auto& [name, kind] : skill.parameter_kinds) names.insert(name);
    return {names.begin(), names.end()};
  }

  // The program exists. Its text is checked by the .prog parser itself, with the named
  // positions and the skill's parameters, in aura-host --check (runtime/task_check.hpp:
  // the task area sits below the action area and cannot call it).
  void check_program(const Document& doc, const Skill& skill, const std::string& at) {
    if (!skill.program) return;
    const std::string where = member(skill.definition, "program") ? child(at, "program") : child(at, "instance_of");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(dir_ / *skill.program, ec))
      error(doc, where, "found " + quote_text(*skill.program) + ", which does not exist in the task folder, expected a program file");
  }

  std::set<std::string> disabled_reported_;
  std::filesystem::path dir_;
  std::string profile_;
  std::vector<std::string> overrides_;  // --set key.path=value, applied before validation
  Task task_;
  std::vector<Diagnostic> diags_;
};

}  // namespace

Skill instantiate_skill(const Task& task, std::string_view skill_id, const std::map<std::string, Value>& arguments) {
  Document doc;
  doc.file = task.files.skills.string();
  std::vector<Diagnostic> out;
  const Skill* skill = task.find_skill(skill_id);
  if (!skill) {
    std::vector<std::string> ids;
    for (const Skill& s : task.skills) ids.push_back(s.id);
    out.push_back(doc.at("/skills", "found no skill " + quote_text(skill_id) + ", expected one of: " + join(ids)));
    throw DiagnosticError(out);
  }
  const std::string at = child("/skills", static_cast<std::size_t>(skill - task.skills.data()));
  if (arguments.empty() && (skill->parameter_kinds.empty() || skill->instance_of)) return *skill;

  Skill result = *skill;
  for (const auto& [name, value] : arguments) {
    auto kind = skill->parameter_kinds.find(name);
    if (kind == skill->parameter_kinds.end()) {
      std::vector<std::string> names;
      for (const auto& [n, k] : skill->parameter_kinds) names.push_back(n);
      out.push_back(doc.at(at, "found the argument " + quote_text(name) + ", expected a parameter of " + skill->id + ": " + join(names)));
      continue;
    }
    if (auto problem = parameter_problem(task, kind->second, value))
      out.push_back(doc.at(at, "found " + describe_value(value) + " for the " + to_string(kind->second) + " parameter " +
                                   quote_text(name) + ", expected " + *problem));
    result.parameters.insert_or_assign(name, value);
  }
  for (const auto& [name, kind] : skill->parameter_kinds)
    if (!result.parameters.count(name))
      out.push_back(doc.at(at, "missing the argument " + quote_text(name) + ", expected a " + to_string(kind) + " for " + skill->id));
  if (!out.empty()) throw DiagnosticError(out);

  std::map<std::string, std::string> bindings;
  for (const auto& [name, value] : result.parameters) bindings.emplace(name, format_value(value));
  const Skill* base = skill->instance_of ? task.find_skill(*skill->instance_of) : nullptr;
  auto source = [&](const char* key) -> const json* {
    if (const json* own = member(skill->definition, key)) return own;
    return base ? member(base->definition, key) : nullptr;
  };
  auto substituted = [&](const json& value) {
    if (value.is_string()) return json(substitute(value.get<std::string>(), bindings));
    json object = json::object();
    for (const auto& [k, v] : value.items()) object[substitute(k, bindings)] = v.is_string() ? json(substitute(v.get<std::string>(), bindings)) : v;
    return object;
  };
  result.preconditions = Expression();
  result.effects.clear();
  if (const json* pre = source("preconditions")) result.preconditions = parse_condition_of(doc, task, child(at, "preconditions"), substituted(*pre), out);
  if (const json* eff = source("effects")) {
    bool ok = false;
    Expression effects = parse_condition_of(doc, task, child(at, "effects"), substituted(*eff), out, &ok);
    if (ok) {
      if (auto assignments = effects.as_assignments())
        for (auto& [f, v] : *assignments) result.effects.push_back({f, v});
      else
        out.push_back(doc.at(child(at, "effects"), "found " + quote_text(effects.text()) + ", expected field == value terms joined by and"));
    }
  }
  if (!out.empty()) throw DiagnosticError(out);
  return result;
}

Task load_task(const std::filesystem::path& dir, const LoadOptions& options) { return Loader(dir, options.profile, options.overrides).run(); }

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
