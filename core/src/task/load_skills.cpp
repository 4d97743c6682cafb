// robot_skills.json: skills, templates and their instances (skill_resolver.hpp), with
// their parameters, {token} conditions, executors and programs; and instantiate_skill().
#include "loader_impl.hpp"

namespace aura::task::detail {

void Loader::build_skills(const Document& doc) {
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
    const SkillResolution resolution = resolve_instance(s, [&entries](std::string_view key) -> const json* {
      auto it = entries.find(std::string(key));
      return it == entries.end() ? nullptr : it->second;
    });
    if (resolution.problem != InstanceProblem::none) {
      error(doc, child(at, "instance_of"), instance_problem_text(resolution, join(template_ids(entries))));
      continue;
    }
    task_.skills.push_back(build_skill(doc, resolution.entry, at));
  }
}

std::vector<std::string> Loader::template_ids(const std::map<std::string, const json*>& entries) {
  std::vector<std::string> out;
  for (const auto& [id, entry] : entries)
    if (member(*entry, "parameter_kinds")) out.push_back(id);
  return out;
}

Skill Loader::build_skill(const Document& doc, const SkillEntry& entry, const std::string& at) {
  const json& s = *entry.own;
  const json* base = entry.base;
  Skill skill;
  skill.id = string_or(s, "id");
  skill.definition = s;
  auto text = [&](const char* key) {
    const json* v = entry.field(key);
    return v && v->is_string() ? v->get<std::string>() : std::string();
  };
  skill.category = text("category");
  skill.description = text("description");
  skill.executor = text("executor");
  if (const json* p = entry.field("program"); p && p->is_string()) skill.program = p->get<std::string>();
  if (base) skill.instance_of = string_or(s, "instance_of");
  if (const json* d = entry.field("estimated_duration_s"); d && d->is_number()) skill.estimated_duration_s = d->get<double>();
  skill.trigger_after_steps = strings_of(s, "trigger_after_steps");
  if (const json* p = member(s, "parameters"); p && p->is_object())
    for (const auto& [k, v] : p->items())
      if (auto value = value_from_json(v)) skill.parameters.emplace(k, *value);
  if (const json* k = entry.field("parameter_kinds"); k && k->is_object())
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
    const json* v = entry.field(key);
    where = child(at, entry.owns(key) ? key : "instance_of");
    if (!v) return std::nullopt;
    return substitute_json(*v, bindings);
  };
  check_tokens(doc, skill, entry, at);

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

void Loader::check_executor(const Document& doc, const Skill& skill, const std::string& at) {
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

std::optional<std::string> Loader::parameter_value_problem(ParameterKind kind, const Value& value) const {
  return parameter_problem(task_, kind, value);
}

bool Loader::check_parameters(const Document& doc, const Skill& skill, bool instance, const std::string& at) {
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

std::vector<std::string> Loader::kind_names(const Skill& skill) {
  std::vector<std::string> out;
  for (const auto& [name, kind] : skill.parameter_kinds) out.push_back(name);
  return out;
}

std::map<std::string, std::string> Loader::token_bindings(const Skill& skill, bool is_template) const {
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

json Loader::substitute_json(const json& value, const std::map<std::string, std::string>& bindings) {
  if (value.is_string()) return substitute(value.get<std::string>(), bindings);
  if (!value.is_object()) return value;
  json out = json::object();
  for (const auto& [k, v] : value.items()) out[substitute(k, bindings)] = v.is_string() ? json(substitute(v.get<std::string>(), bindings)) : v;
  return out;
}

void Loader::check_tokens(const Document& doc, const Skill& skill, const SkillEntry& entry, const std::string& at) {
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
  for (const char* key : {"preconditions", "effects"})
    if (const json* value = entry.field(key)) scan(*value, child(at, entry.owns(key) ? key : "instance_of"));
}

std::vector<std::string> Loader::parameter_names(const Skill& skill) {
  std::set<std::string> names;
  for (const auto& [name, value] : skill.parameters) names.insert(name);
  for (const auto& [name, kind] : skill.parameter_kinds) names.insert(name);
  return {names.begin(), names.end()};
}

void Loader::check_program(const Document& doc, const Skill& skill, const std::string& at) {
  if (!skill.program) return;
  const std::string where = member(skill.definition, "program") ? child(at, "program") : child(at, "instance_of");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(dir_ / *skill.program, ec))
    error(doc, where, "found " + quote_text(*skill.program) + ", which does not exist in the task folder, expected a program file");
}

}  // namespace aura::task::detail

namespace aura::task {

Skill instantiate_skill(const Task& task, std::string_view skill_id, const std::map<std::string, Value>& arguments) {
  using namespace detail;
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
  const SkillEntry entry = resolve_instance(task, *skill);
  auto substituted = [&](const json& value) {
    if (value.is_string()) return json(substitute(value.get<std::string>(), bindings));
    json object = json::object();
    for (const auto& [k, v] : value.items()) object[substitute(k, bindings)] = v.is_string() ? json(substitute(v.get<std::string>(), bindings)) : v;
    return object;
  };
  result.preconditions = Expression();
  result.effects.clear();
  if (const json* pre = entry.field("preconditions")) result.preconditions = parse_condition_of(doc, task, child(at, "preconditions"), substituted(*pre), out);
  if (const json* eff = entry.field("effects")) {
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

}  // namespace aura::task
