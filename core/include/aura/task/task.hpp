// aura/task/task.hpp -- a loaded, validated task (paper §3.7; docs/configuration.md).
//
// A Task is the in-memory form of a task folder: task_dag.json, task_profile.json|yaml,
// state_schema.json, robot_skills.json, initial_scene.json, named_positions.json and
// programs/. load_task() (aura/task/loader.hpp) builds one and guarantees, when it returns,
// that every cross-file reference resolves: DAG ids, phases, fields in expressions, skill
// executors, program files, named positions. All types are plain values (copyable); a Task
// does not change after loading (the world model keeps the changing state).
//
// Fields addressable in expressions and in the world model:
//   <variable>              a state variable (state_schema.json)
//   <object>.location       a region id, an agent id (held by) or "unknown"
//   <object>.<attribute>    an attribute declared in the object's initial "attributes"
//   <agent>.status          robot agents: idle | busy | error | unavailable
//   steps.<node_id>         pending | in_progress | completed
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/workflow_config.hpp"
#include "aura/task/expression.hpp"

namespace aura::task {

// ---- task_dag.json -----------------------------------------------------------------------

enum class Assignee { human, robot, either };
const char* to_string(Assignee assignee);

enum class StepStatus { pending, in_progress, completed };
const char* to_string(StepStatus status);

struct Phase {
  std::string id;
  std::string description;
};

struct Node {
  std::string id;
  std::string description;
  std::string phase;                    // a Phase id
  std::vector<std::string> depends_on;  // Node ids (the start node depends on nothing)
  Assignee assignee = Assignee::human;
  std::vector<std::string> visual_cues;
};

struct Dag {
  std::string task;
  std::string description;
  std::string start;                  // a Node id
  std::vector<std::string> terminal;  // Node ids, at least one
  std::vector<Phase> phases;          // in file order
  std::vector<Node> nodes;            // in file order

  const Node* find(std::string_view id) const;
  const Phase* find_phase(std::string_view id) const;
  // Node ids in a topological order; ties broken by file order (deterministic).
  std::vector<std::string> topological_order() const;
  // Nodes of one phase, in file order.
  std::vector<const Node*> nodes_in_phase(std::string_view phase) const;
  bool is_terminal(std::string_view id) const;
};

// ---- state_schema.json -------------------------------------------------------------------

enum class VariableType { boolean, integer, number, string, enumeration };
const char* to_string(VariableType type);  // "boolean" ... "enum"

struct Variable {
  std::string name;
  VariableType type = VariableType::string;
  std::string description;
  std::vector<std::string> values;  // enum only: the allowed values, in file order
  std::optional<double> minimum;    // integer and number only
  std::optional<double> maximum;
  Value default_value;              // always present after loading, of the variable's type
  std::vector<std::string> owners = {};  // "owners": the monitors that alone may write it; empty = any
  FieldType field_type() const;
};

struct StateSchema {
  std::vector<Variable> variables;  // sorted by name (a JSON object has no order)
  const Variable* find(std::string_view name) const;
};

// ---- initial_scene.json ------------------------------------------------------------------

struct Region {
  std::string id;
  std::string kind;  // table | shelf | area | container | station | other
  std::string description;
  nlohmann::json extensions = nlohmann::json::object();  // the x-* fields, as given
};

struct Object {
  std::string id;
  std::string object_class;  // "class" in the file
  std::string description;
  std::string location;      // a region id, an agent id, or "unknown"
  std::map<std::string, Value> attributes;  // each attribute's type is fixed by its value
  nlohmann::json extensions = nlohmann::json::object();
};

enum class AgentKind { human, robot };
const char* to_string(AgentKind kind);

struct Agent {
  std::string id;
  AgentKind kind = AgentKind::human;
  std::string description;
  std::string status;  // robots: idle | busy | error | unavailable; empty for humans
};

struct Relation {
  std::string subject;   // object, region or agent id
  std::string relation;  // on | in | near | held_by | left_of | right_of | above | below
  std::string object;    // object, region or agent id
};

struct Scene {
  std::vector<Region> regions;
  std::vector<Object> objects;
  std::vector<Agent> agents;
  std::vector<Relation> relations;

  const Region* find_region(std::string_view id) const;
  const Object* find_object(std::string_view id) const;
  const Agent* find_agent(std::string_view id) const;
  // Every value a location may take: region ids, agent ids, then "unknown".
  std::vector<std::string> location_values() const;
};

// ---- robot_skills.json -------------------------------------------------------------------

// The kinds a skill parameter may declare (parameter_kinds): object/region/location values
// must name a scene object / region / location.
enum class ParameterKind { object, region, location, string, number, integer, boolean };
const char* to_string(ParameterKind kind);

struct Assignment {
  std::string field;
  Value value;
};

struct Skill {
  std::string id;
  std::string category;  // transport | process | cleaning | motion | gripper | utility
  std::string description;
  std::string executor;  // a skill_executors entry's name in workflow_config
  std::optional<std::string> program;  // relative to the task dir ("programs/x.prog")
  std::optional<std::string> instance_of;  // the template skill this one instantiates
  std::map<std::string, Value> parameters;  // bound arguments / defaults
  std::map<std::string, ParameterKind> parameter_kinds;  // what a caller may set
  std::vector<std::string> trigger_after_steps;          // Node ids
  Expression preconditions;  // bound; always_true() when none were given
  std::vector<Assignment> effects;  // applied to the world model on completion, in order
  double estimated_duration_s = 0.0;
  nlohmann::json definition;  // the robot_skills.json entry as written

  // Dispatched by the behaviour tree without a model call when its trigger steps are
  // completed and its preconditions hold; skills without trigger steps run only on
  // request (model fallback, reactive rule, action mapping).
  bool auto_dispatch() const { return !trigger_after_steps.empty(); }
};

// ---- named_positions.json ----------------------------------------------------------------

struct Pose {
  std::array<double, 3> position{};     // metres, robot base frame
  std::array<double, 4> orientation{};  // unit quaternion, w first
};

struct NamedPosition {
  std::string name;
  std::optional<std::array<double, 6>> joints;  // radians
  std::optional<Pose> pose;  // at least one of joints and pose is present
  std::string description;
};

// ---- task_profile.json | task_profile.yaml -----------------------------------------------

struct SafetyRule {
  std::string id;
  Expression condition;  // when it holds, the engine aborts (or does `decision`)
  std::string message;
  std::string decision = "ABORT";  // ABORT | WAIT | ASK_HUMAN | SPEAK
};

struct ReactiveRule {
  enum class Trigger { gesture, utterance, timer, event };
  std::string id;
  Trigger on = Trigger::event;
  std::string match;                  // gesture / event name, or utterance keyword(s)
  std::optional<double> every_s;      // timer: period
  std::optional<double> after_s;      // timer: one-shot delay from task start
  Expression condition;               // must also hold (always_true() when absent)
  std::string decision;               // EXECUTE_ACTION | SPEAK | ASK_HUMAN | WAIT | ABORT | COMPLETE_TASK
  std::optional<std::string> skill;   // EXECUTE_ACTION: the skill id
  std::map<std::string, Value> parameters;  // EXECUTE_ACTION: arguments
  std::string message;                // SPEAK / ASK_HUMAN text
};
const char* to_string(ReactiveRule::Trigger trigger);

struct ModelEndpoint {
  std::string name;
  std::string base_url;     // OpenAI-compatible, e.g. http://127.0.0.1:8080/v1
  std::string model;
  std::string api_key_env;  // the name of the environment variable holding the key; may be empty
  double timeout_s = 30.0;
  int max_retries = 3;
  double temperature = 0.0;
  std::optional<int> max_tokens;
};

struct IntentConfig {
  double confidence_threshold = 0.5;  // below it the engine falls back to the model
};

// The declared goal of a task whose behaviour is steered by configuration (cuboid_sorting):
// the text is given to the model; when `achieved` holds the engine completes the task.
struct Goal {
  std::string description;
  Expression achieved;
};

struct Profile {
  std::string name;
  std::string description;
  std::string sop;
  WorkflowConfig workflow;
  std::vector<SafetyRule> safety_rules;
  std::vector<ReactiveRule> reactive_rules;
  std::map<std::string, ModelEndpoint> model_endpoints;  // by name; "default" is used unless a plugin names another
  std::map<std::string, std::string> action_mapping;     // abstract action -> skill id
  IntentConfig intent;
  std::optional<Goal> goal;
  // "field_owners": field path (a state variable, <object>.<attribute>, <object>.location,
  // <agent>.status) -> the monitor instances that alone may write it.
  std::map<std::string, std::vector<std::string>> field_owners = {};
};

// ---- the task ----------------------------------------------------------------------------

struct TaskFiles {  // the files a task was loaded from (absolute)
  std::filesystem::path dag, profile, state_schema, skills, scene, named_positions;
};

struct Task {
  std::string name;            // the DAG's "task"
  std::filesystem::path dir;   // absolute
  TaskFiles files;
  Dag dag;
  Profile profile;
  StateSchema state;
  std::vector<Skill> skills;   // in file order
  Scene scene;
  std::map<std::string, NamedPosition> named_positions;

  // Each file's content as loaded (the YAML profile converted to JSON).
  nlohmann::json dag_json, profile_json, state_schema_json, skills_json, scene_json,
      named_positions_json;

  const Skill* find_skill(std::string_view id) const;
  // The type of any addressable field (see the top of this file); nullopt if none.
  std::optional<FieldType> field_type(std::string_view field) const;
  // The initial value of every addressable field, sorted by field name: variable
  // defaults, object locations and attributes, agent statuses, every step "pending".
  std::map<std::string, Value> initial_fields() const;
  // Every owned field and its owners: the state variables' "owners" and the profile's
  // "field_owners" (the loader refuses a field given owners in both places).
  std::map<std::string, std::vector<std::string>> field_owners() const;
};

// Resolves field types against a task (what bind() needs).
class TaskFieldTypes final : public FieldTypeResolver {
 public:
  explicit TaskFieldTypes(const Task& task) : task_(task) {}
  std::optional<FieldType> type_of(std::string_view field) const override {
    return task_.field_type(field);
  }

 private:
  const Task& task_;
};

}  // namespace aura::task
