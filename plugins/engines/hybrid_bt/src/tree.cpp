#include "auraplug/hybrid_bt/tree.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

#include "aura/json/diagnostic.hpp"
#include "aura/task/loader.hpp"

namespace aura::hybrid_bt {

namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string trim(std::string_view text) {
  std::size_t begin = 0;
  std::size_t end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return std::string(text.substr(begin, end - begin));
}

std::vector<std::string> split_keywords(std::string_view match) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= match.size()) {
    const std::size_t bar = match.find('|', start);
    const std::size_t end = bar == std::string_view::npos ? match.size() : bar;
    std::string keyword = lower(trim(match.substr(start, end - start)));
    if (!keyword.empty()) out.push_back(std::move(keyword));
    if (bar == std::string_view::npos) break;
    start = bar + 1;
  }
  return out;
}

// Every binding of a template's object / region / location parameters, instantiated; empty
// when a parameter has another kind or there are more than kMaxInstances bindings.
std::vector<task::Skill> enumerate_instances(const task::Task& task, const task::Skill& skill) {
  std::vector<std::pair<std::string, std::vector<std::string>>> choices;
  std::size_t total = 1;
  for (const auto& [name, kind] : skill.parameter_kinds) {
    std::vector<std::string> ids;
    if (kind == task::ParameterKind::object) {
      for (const auto& object : task.scene.objects) ids.push_back(object.id);
    } else if (kind == task::ParameterKind::region) {
      for (const auto& region : task.scene.regions) ids.push_back(region.id);
    } else if (kind == task::ParameterKind::location) {
      ids = task.scene.location_values();
    } else {
      return {};
    }
    if (ids.empty()) return {};
    total *= ids.size();
    if (total > kMaxInstances) return {};
    choices.emplace_back(name, std::move(ids));
  }
  std::vector<task::Skill> out;
  std::vector<std::size_t> at(choices.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    std::map<std::string, task::Value> arguments;
    for (std::size_t i = 0; i < choices.size(); ++i) arguments.emplace(choices[i].first, task::Value(choices[i].second[at[i]]));
    try {
      out.push_back(task::instantiate_skill(task, skill.id, arguments));
    } catch (const DiagnosticError&) {
      // A binding the task rejects (e.g. a value the precondition's field cannot take) is no instance.
    }
    for (std::size_t i = choices.size(); i-- > 0;) {
      if (++at[i] < choices[i].second.size()) break;
      at[i] = 0;
    }
  }
  return out;
}

DecisionType safety_decision(const std::string& text) {
  return decision_type_from_string(text).value_or(DecisionType::abort);
}

Diagnostic config_problem(const std::string& pointer, std::string message) {
  Diagnostic d;
  d.file = "decision_engine config";
  d.pointer = pointer;
  d.message = std::move(message);
  return d;
}

std::string resolve_confidence_field(const task::Task& task, const EngineConfig& config, std::vector<Diagnostic>& problems) {
  auto numeric = [&](const std::string& name) {
    const auto* variable = task.state.find(name);
    return variable && (variable->type == task::VariableType::number || variable->type == task::VariableType::integer);
  };
  if (!config.intent_confidence_field.empty()) {
    if (!numeric(config.intent_confidence_field)) {
      problems.push_back(config_problem("/intent/confidence_field",
                                        "found \"" + config.intent_confidence_field +
                                            "\", expected a number or integer state variable of the task"));
      return {};
    }
    return config.intent_confidence_field;
  }
  const std::string fallback = "predicted_next_action_confidence";
  return numeric(fallback) ? fallback : std::string();
}

}  // namespace

const SkillLeaf* CompiledTree::find_skill(std::string_view id) const {
  for (const auto& leaf : skills)
    if (leaf.skill->id == id) return &leaf;
  return nullptr;
}

const SkillLeaf* CompiledTree::find_action(std::string_view name) const {
  if (const SkillLeaf* leaf = find_skill(name)) return leaf;
  const auto& mapping = task->profile.action_mapping;
  const auto it = mapping.find(std::string(name));
  return it == mapping.end() ? nullptr : find_skill(it->second);
}

std::size_t CompiledTree::node_count() const {
  // A tick that reaches the last branch has visited every node.
  return nodes_visited({config.mode == Mode::llm_only ? Branch::model : Branch::idle, 0, true});
}

std::size_t CompiledTree::nodes_visited(const TickPath& path) const {
  std::size_t count = 2;  // the root selector and the safety branch
  if (path.decided == Branch::safety) return count + path.leaf + 1;
  count += safety.size();
  if (config.mode == Mode::llm_only) return count + 1;  // the model leaf
  count += 1;  // the reactive branch
  if (path.decided == Branch::reactive) return count + path.leaf + 1;
  count += reactive.size() + (phrases.empty() ? 0 : 1) + 1 + (path.dispatch_leaves ? dispatch.size() : 0);
  if (path.decided == Branch::dispatch) return count;
  count += 1;  // the fallback leaf
  if (path.decided == Branch::fallback) return count;
  return count + 1;  // the idle leaf
}

nlohmann::json bound_arguments(const task::Skill& skill) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, value] : skill.parameters) out[name] = task::to_json(value);
  return out;
}

namespace {

// The catalog's leaves (with their instances and whether they serve the goal) and the
// dispatch leaves among them.
void add_skill_leaves(CompiledTree& tree) {
  const task::Task* task = tree.task.get();
  std::set<std::string> goal_fields;
  if (task->profile.goal)
    for (auto& field : task->profile.goal->achieved.fields()) goal_fields.insert(std::move(field));
  auto writes_goal = [&](const task::Skill& skill) {
    for (const auto& effect : skill.effects)
      if (goal_fields.count(effect.field)) return true;
    return false;
  };
  for (const auto& skill : task->skills) {
    SkillLeaf leaf;
    leaf.skill = &skill;
    leaf.label = "auto:" + skill.id;
    leaf.touched_objects = touched_objects(*task, skill);
    leaf.target = skill.parameters.empty() ? nlohmann::json() : bound_arguments(skill);
    if (is_template(skill)) leaf.instances = enumerate_instances(*task, skill);
    leaf.serves_goal = writes_goal(skill);
    for (const auto& instance : leaf.instances) leaf.serves_goal = leaf.serves_goal || writes_goal(instance);
    tree.skills.push_back(std::move(leaf));
  }
  for (std::size_t i = 0; i < tree.skills.size(); ++i)
    if (tree.skills[i].skill->auto_dispatch()) tree.dispatch.push_back(i);
}

// One leaf per reactive rule; a rule running an unknown skill is a problem.
void add_reactive_leaves(CompiledTree& tree, std::vector<Diagnostic>& problems) {
  const task::Task* task = tree.task.get();
  for (std::size_t r = 0; r < task->profile.reactive_rules.size(); ++r) {
    const auto& rule = task->profile.reactive_rules[r];
    ReactiveLeaf leaf;
    leaf.rule = &rule;
    leaf.label = "reactive:" + rule.id;
    leaf.decision = decision_type_from_string(rule.decision).value_or(DecisionType::wait);
    if (rule.on == task::ReactiveRule::Trigger::utterance) leaf.keywords = split_keywords(rule.match);
    if (rule.on != task::ReactiveRule::Trigger::timer)
      leaf.absent = std::string("no ") + task::to_string(rule.on) + " " + (leaf.keywords.empty() ? "" : "containing ") + rule.match;
    if (rule.on == task::ReactiveRule::Trigger::timer) tree.has_timers = true;
    if (leaf.decision == DecisionType::execute_action) {
      bool found = false;
      for (std::size_t i = 0; rule.skill && i < tree.skills.size(); ++i) {
        if (tree.skills[i].skill->id == *rule.skill) {
          leaf.skill = i;
          found = true;
        }
      }
      if (!found) {
        problems.push_back(config_problem("", "reactive rule \"" + rule.id + "\" runs the skill \"" + rule.skill.value_or("") +
                                                  "\", expected a skill of robot_skills.json"));
        continue;
      }
      nlohmann::json target = tree.skills[leaf.skill].target;
      for (const auto& [name, value] : rule.parameters) {
        if (!target.is_object()) target = nlohmann::json::object();
        target[name] = task::to_json(value);
      }
      leaf.target = std::move(target);
    }
    tree.reactive.push_back(std::move(leaf));
  }
}

// The config's expressions and steps, bound against the task.
void bind_config(CompiledTree& tree, std::vector<Diagnostic>& problems) {
  const task::Task* task = tree.task.get();
  const EngineConfig& config = tree.config;
  if (!config.active_work_condition.empty()) {
    try {
      task::Expression expression = task::Expression::parse(config.active_work_condition);
      const auto issues = expression.bind(task::TaskFieldTypes(*task));
      for (const auto& issue : issues)
        problems.push_back(config_problem("/active_work/condition",
                                          "column " + std::to_string(issue.column) + ": " + issue.message));
      if (issues.empty()) tree.active_work = std::move(expression);
    } catch (const task::ExpressionError& error) {
      problems.push_back(config_problem("/active_work/condition",
                                        "column " + std::to_string(error.column()) + ": " + error.detail()));
    }
  }
  for (std::size_t i = 0; i < config.goal_after_steps.size(); ++i) {
    const std::string& step = config.goal_after_steps[i];
    bool known = false;
    for (const auto& node : task->dag.nodes) known = known || node.id == step;
    if (!known) problems.push_back(config_problem("/goal_after_steps/" + std::to_string(i), "found \"" + step + "\", expected a node of the task DAG"));
  }
}

}  // namespace

bool affordance_monitor_enabled(const task::Task& task) {
  const auto& monitors = task.profile.workflow.monitors;
  return std::any_of(monitors.begin(), monitors.end(), [](const auto& use) { return use.enabled && use.plugin == "affordance"; });
}

CompiledTree compile_tree(std::shared_ptr<const task::Task> task, const EngineConfig& config) {
  if (!task) throw std::invalid_argument("compile_tree: no task");
  CompiledTree tree;
  tree.task = task;
  tree.config = config;
  std::vector<Diagnostic> problems;

  for (const auto& rule : task->profile.safety_rules) tree.safety.push_back({&rule, "safety:" + rule.id, safety_decision(rule.decision)});

  add_skill_leaves(tree);
  add_reactive_leaves(tree, problems);
  tree.phrases = compile_phrases(tree);
  tree.human_agents = task::human_agents(*task);
  tree.terminal_steps = task->dag.terminal;

  bind_config(tree, problems);
  tree.intent_confidence_field = resolve_confidence_field(*task, config, problems);
  tree.confidence_threshold = task->profile.intent.confidence_threshold;
  tree.affordance_gate = config.affordance_gate.value_or(affordance_monitor_enabled(*task));

  if (!problems.empty()) throw DiagnosticError(std::move(problems));
  return tree;
}

CompiledTree compile_task_tree(std::shared_ptr<const task::Task> task) {
  if (!task) throw std::invalid_argument("compile_task_tree: no task");
  nlohmann::json config = nlohmann::json::object();
  if (const auto& engine = task->profile.workflow.decision_engine) {
    config = engine->config.is_object() ? engine->config : nlohmann::json::object();
    if (!engine->mode.empty()) config["mode"] = engine->mode;
  }
  const std::string where = task->files.profile.string() + " /workflow_config/decision_engine/config";
  return compile_tree(std::move(task), parse_engine_config(config, where));
}

// ---- printing ----------------------------------------------------------------------------

namespace {

struct PrintNode {
  std::string id;     // DOT node id
  std::string label;  // first line
  std::string detail; // condition / outcome
  int depth = 0;
  bool leaf = false;
};

std::string join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += separator;
    out += items[i];
  }
  return out;
}

std::string in_quotes(std::string_view text) { return "\"" + std::string(text) + "\""; }

std::string reactive_trigger(const ReactiveLeaf& leaf) {
  const auto& rule = *leaf.rule;
  std::string out;
  switch (rule.on) {
    case task::ReactiveRule::Trigger::gesture: out = "on gesture " + rule.match; break;
    case task::ReactiveRule::Trigger::utterance: out = "on utterance containing " + join(leaf.keywords, " | "); break;
    case task::ReactiveRule::Trigger::event: out = "on event " + rule.match; break;
    case task::ReactiveRule::Trigger::timer: {
      std::ostringstream text;
      if (rule.every_s) text << "every " << *rule.every_s << " s";
      if (rule.after_s) text << (rule.every_s ? ", " : "") << "once after " << *rule.after_s << " s";
      out = "timer " + text.str();
      break;
    }
  }
  if (!rule.condition.always_true()) out += " when " + rule.condition.text();
  return out;
}

std::string outcome(DecisionType type, const std::string& message) {
  std::string out = std::string("→ ") + to_string(type);
  if (!message.empty()) out += " " + in_quotes(message);
  return out;
}

std::vector<PrintNode> print_nodes(const CompiledTree& tree) {
  std::vector<PrintNode> nodes;
  const auto& task = *tree.task;
  nodes.push_back({"root", "selector " + task.name + " (mode " + to_string(tree.config.mode) + ")", "", 0, false});
  nodes.push_back({"safety", "1 safety", "first rule that holds wins", 1, false});
  for (const auto& leaf : tree.safety) {
    nodes.push_back({"safety_" + leaf.rule->id, "safety:" + leaf.rule->id,
                     "when " + leaf.rule->condition.text() + " " + outcome(leaf.decision, leaf.rule->message), 2, true});
  }
  if (tree.config.mode == Mode::llm_only) {
    nodes.push_back({"model", "2 model", "every decision from the model, restricted to the skill catalog; refused answers → WAIT", 1, true});
    return nodes;
  }
  nodes.push_back({"reactive", "2 reactive", "first rule whose trigger and condition hold wins", 1, false});
  for (const auto& leaf : tree.reactive) {
    std::string result = outcome(leaf.decision, leaf.rule->message);
    if (leaf.decision == DecisionType::execute_action) result += " " + tree.skills[leaf.skill].skill->id;
    nodes.push_back({"reactive_" + leaf.rule->id, "reactive:" + leaf.rule->id, reactive_trigger(leaf) + " " + result, 2, true});
  }
  if (!tree.phrases.empty()) {
    std::vector<std::string> phrases;
    for (const auto& phrase : tree.phrases) phrases.push_back(join(phrase.words, " ") + " → " + tree.skills[phrase.skill].skill->id);
    nodes.push_back({"reactive_action_mapping", std::string(kActionMappingLabel),
                     "on an unhandled utterance naming " + join(phrases, " | ") + " → EXECUTE_ACTION", 2, true});
  }
  nodes.push_back({"dispatch", "3 dispatch", "robot idle; exactly one eligible skill → EXECUTE_ACTION; two or more → conflict", 1, false});
  for (std::size_t index : tree.dispatch) {
    const auto& leaf = tree.skills[index];
    std::string detail = "trigger " + join(leaf.skill->trigger_after_steps, ", ") + " completed";
    if (!leaf.skill->preconditions.always_true()) detail += "; " + leaf.skill->preconditions.text();
    detail += "; not running, not done";
    if (tree.config.held_objects_block && !leaf.touched_objects.empty())
      detail += "; no human holds " + join(leaf.touched_objects, ", ");
    nodes.push_back({"auto_" + leaf.skill->id, "auto:" + leaf.skill->id, detail + " → EXECUTE_ACTION", 2, true});
  }
  std::vector<std::string> triggers = {"conflict", "unhandled gesture", "unhandled utterance"};
  if (!tree.intent_confidence_field.empty() && tree.config.fallback_on_low_confidence) {
    std::ostringstream text;
    text << tree.intent_confidence_field << " < " << tree.confidence_threshold;
    triggers.push_back(text.str());
  }
  if (tree.config.mode != Mode::bt_only && tree.task->profile.goal) {
    std::ostringstream text;
    text << "goal not achieved (robot idle; again after a run ends or every " << tree.config.goal_retry_s << " s)";
    triggers.push_back(text.str());
  }
  if (tree.config.mode == Mode::bt_only) {
    nodes.push_back({"fallback", "4 fallback:ask_human", "on " + join(triggers, " | ") + " → ASK_HUMAN (clarifying question)", 1, true});
  } else {
    nodes.push_back({"fallback", "4 fallback:llm", "on " + join(triggers, " | ") + " → model, answer checked against the catalog and the gates", 1, true});
  }
  nodes.push_back({"idle", "5 idle", "terminal step " + join(tree.terminal_steps, ", ") + " completed → COMPLETE_TASK, else WAIT", 1, true});
  return nodes;
}

std::string dot_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string tree_to_text(const CompiledTree& tree) {
  std::string out;
  for (const auto& node : print_nodes(tree)) {
    out.append(static_cast<std::size_t>(node.depth) * 2, ' ');
    out += node.label;
    if (!node.detail.empty()) out += "  [" + node.detail + "]";
    out += '\n';
  }
  return out;
}

std::string tree_to_dot(const CompiledTree& tree) {
  const auto nodes = print_nodes(tree);
  std::string out = "digraph hybrid_bt {\n  rankdir=LR;\n  node [fontname=\"Helvetica\", fontsize=10];\n";
  for (const auto& node : nodes) {
    out += "  \"" + node.id + "\" [shape=" + (node.leaf ? "box" : "ellipse") + ", label=\"" + dot_escape(node.label);
    if (!node.detail.empty()) out += "\\n" + dot_escape(node.detail);
    out += "\"];\n";
  }
  // Each node hangs under the nearest preceding node one level up, in priority order.
  std::vector<const PrintNode*> parents;
  for (const auto& node : nodes) {
    parents.resize(static_cast<std::size_t>(node.depth));
    if (!parents.empty()) out += "  \"" + parents.back()->id + "\" -> \"" + node.id + "\";\n";
    parents.push_back(&node);
  }
  out += "}\n";
  return out;
}

}  // namespace aura::hybrid_bt
