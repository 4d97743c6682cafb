// task_profile.json | .yaml: workflow_config, rules, model endpoints, the goal; then the
// references from the profile to the other files (checked once the skills are built).
#include "loader_impl.hpp"

namespace aura::task::detail {

bool Loader::fields_known() const {
  return !task_.files.dag.empty() && !task_.files.state_schema.empty() && !task_.files.scene.empty();
}

bool Loader::skills_known() const { return !task_.files.skills.empty(); }

Expression Loader::parse_condition(const Document& doc, const std::string& at, const json& value, bool* ok) {
  return parse_condition_of(doc, task_, at, value, diags_, ok, fields_known());
}

void Loader::build_profile(const Document& doc) {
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
    profile.workflow = parse_workflow_config(*workflow, doc.file, "/workflow_config", parsed);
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

void Loader::check_profile_references(const Document& doc) {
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
        else if (skills_known() && !task_.find_skill(*rule.skill))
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
      if (skill.is_string() && skills_known() && !task_.find_skill(skill.get<std::string>()))
        error(doc, child("/action_mapping", action),
              "found the skill " + quote_text(skill.get<std::string>()) + ", expected a skill id: " + join(skill_ids()));
  if (const std::string& d = profile.workflow.dialogue.on_timeout; d != "wait" && skills_known() && !task_.find_skill(d))
    error(doc, "/workflow_config/dialogue/on_timeout",
          "found " + quote_text(d) + ", expected \"wait\" or a skill id: " + join(skill_ids()));
  if (const auto& engine = profile.workflow.decision_engine;
      engine && engine->enabled && !engine->mode.empty() && engine->mode != "bt-only" && profile.model_endpoints.empty())
    error(doc, "/workflow_config/decision_engine",
          "found mode " + quote_text(engine->mode) + " without any model_endpoints, expected a \"default\" endpoint or mode \"bt-only\"");
}

std::vector<std::string> Loader::skill_ids() const {
  std::vector<std::string> out;
  for (const Skill& skill : task_.skills) out.push_back(skill.id);
  return out;
}

}  // namespace aura::task::detail
