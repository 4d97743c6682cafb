#include "aura/twin/script.hpp"

#include "human_keypoints.hpp"


#include "aura/json/parse.hpp"
#include "aura/json/text_file.hpp"
#include "aura/json/schema.hpp"

namespace aura::twin {

namespace {

constexpr const char* kSchema = R"JSON({
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "twin.json: the workspace twin's performer script",
  "type": "object",
  "required": ["render", "work_region", "regions", "objects", "human", "missing", "steps", "interventions"],
  "additionalProperties": false,
  "properties": {
    "description": {"type": "string"},
    "seed": {"type": "integer", "minimum": 0, "maximum": 9007199254740991},
    "tail_s": {"type": "number", "minimum": 0, "maximum": 60},
    "stall_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 86400},
    "emit_poses": {"type": "boolean"},
    "emit_attributes": {"type": "boolean"},
    "keypoints": {
      "type": "object", "additionalProperties": false, "required": ["shoulder_z_m", "hand_z_m"],
      "properties": {
        "shoulder_z_m": {"type": "number", "minimum": -1, "maximum": 2},
        "hand_z_m": {"type": "number", "minimum": -1, "maximum": 2},
        "reaches": {"type": "array", "items": {
          "type": "object", "additionalProperties": false,
          "required": ["skill", "after_s", "approach_s", "hold_s", "hand", "to_m"],
          "properties": {
            "skill": {"type": "string", "minLength": 1},
            "after_s": {"type": "number", "minimum": 0, "maximum": 600},
            "approach_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 60},
            "hold_s": {"type": "number", "minimum": 0, "maximum": 600},
            "hand": {"enum": [0, 1]},
            "to_m": {"type": "array", "items": {"type": "number", "minimum": -3, "maximum": 3}, "minItems": 3, "maxItems": 3}}}}
      }
    },
    "render": {
      "type": "object", "additionalProperties": false,
      "required": ["width", "height", "fps", "base_px", "px_per_m"],
      "properties": {
        "width": {"type": "integer", "minimum": 32, "maximum": 4096},
        "height": {"type": "integer", "minimum": 32, "maximum": 4096},
        "fps": {"type": "number", "exclusiveMinimum": 0, "maximum": 120},
        "base_px": {"$ref": "#/$defs/vec2"},
        "px_per_m": {"type": "number", "exclusiveMinimum": 0, "maximum": 100000}
      }
    },
    "work_region": {"type": "string", "minLength": 1},
    "regions": {
      "type": "object",
      "additionalProperties": {
        "type": "object", "additionalProperties": false,
        "required": ["center_m", "size_m", "color_hsv"],
        "properties": {
          "center_m": {"$ref": "#/$defs/vec2"},
          "size_m": {"$ref": "#/$defs/size2"},
          "color_hsv": {"$ref": "#/$defs/hsv"}
        }
      }
    },
    "objects": {
      "type": "object",
      "additionalProperties": {
        "type": "object", "additionalProperties": false,
        "required": ["shape", "size_m", "color_hsv", "slots"],
        "properties": {
          "shape": {"enum": ["circle", "box"]},
          "size_m": {"$ref": "#/$defs/size2"},
          "color_hsv": {"$ref": "#/$defs/hsv"},
          "slots": {"type": "object", "additionalProperties": {"$ref": "#/$defs/vec2"}},
          "graspable": {"type": "boolean"}
        }
      }
    },
    "human": {
      "type": "object", "additionalProperties": false,
      "required": ["shoulders_m", "rest_m", "color_hsv"],
      "properties": {
        "shoulders_m": {"type": "array", "prefixItems": [{"$ref": "#/$defs/vec2"}, {"$ref": "#/$defs/vec2"}], "minItems": 2, "maxItems": 2},
        "rest_m": {"type": "array", "prefixItems": [{"$ref": "#/$defs/vec2"}, {"$ref": "#/$defs/vec2"}], "minItems": 2, "maxItems": 2},
        "color_hsv": {"$ref": "#/$defs/hsv"},
        "arm_width_m": {"type": "number", "exclusiveMinimum": 0, "maximum": 0.5}
      }
    },
    "missing": {"$ref": "#/$defs/missing"},
    "steps": {
      "type": "object",
      "additionalProperties": {
        "type": "object", "additionalProperties": false,
        "properties": {
          "duration_s": {"type": "number", "minimum": 0, "maximum": 3600},
          "jitter_s": {"type": "number", "minimum": 0, "maximum": 600},
          "touch": {"type": "array", "items": {"type": "string", "minLength": 1}},
          "carry": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}},
          "needs": {"type": "array", "items": {"type": "string", "minLength": 1}},
          "missing": {"$ref": "#/$defs/missing"},
          "state": {"type": "object"},
          "attributes": {
            "type": "object",
            "additionalProperties": {"type": "object", "additionalProperties": {"type": ["string", "number", "boolean"]}}
          },
          "by_skill": {"type": "string", "minLength": 1},
          "done_when": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}},
          "fallback_after_s": {"type": "number", "minimum": 0, "maximum": 3600}
        }
      }
    },
    "initiatives": {
      "type": "array",
      "items": {
        "type": "object", "additionalProperties": false,
        "required": ["step", "probability", "carry"],
        "properties": {
          "step": {"type": "string", "minLength": 1},
          "probability": {"type": "number", "minimum": 0, "maximum": 1},
          "duration_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 3600},
          "carry": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}}
        }
      }
    },
    "interventions": {
      "type": "array",
      "items": {
        "type": "object", "additionalProperties": false,
        "required": ["skill", "step", "at"],
        "properties": {
          "skill": {"type": "string", "minLength": 1},
          "step": {"type": "string", "minLength": 1},
          "at": {"enum": ["start", "end"]},
          "offset_s": {"type": "number", "minimum": -600, "maximum": 600},
          "parameters": {"type": "object", "additionalProperties": {"type": ["string", "number", "boolean"]}}
        }
      }
    }
  },
  "$defs": {
    "vec2": {"type": "array", "items": {"type": "number", "minimum": -100000, "maximum": 100000}, "minItems": 2, "maxItems": 2},
    "size2": {"type": "array", "items": {"type": "number", "exclusiveMinimum": 0, "maximum": 100}, "minItems": 2, "maxItems": 2},
    "hsv": {"type": "array", "prefixItems": [{"type": "integer", "minimum": 0, "maximum": 179},
                                            {"type": "integer", "minimum": 0, "maximum": 255},
                                            {"type": "integer", "minimum": 0, "maximum": 255}],
            "minItems": 3, "maxItems": 3},
    "missing": {
      "type": "object", "additionalProperties": false,
      "required": ["policy"],
      "properties": {
        "policy": {"enum": ["wait", "fetch", "ask"]},
        "after_s": {"type": "number", "minimum": 0, "maximum": 3600},
        "fetch_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 3600},
        "ask_text": {"type": "string", "minLength": 1}
      }
    }
  }
})JSON";

Vec2 vec2(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>()}; }
Hsv hsv(const nlohmann::json& j) { return {j[0].get<int>(), j[1].get<int>(), j[2].get<int>()}; }

MissingRule missing_rule(const nlohmann::json& j) {
  MissingRule rule;
  const std::string policy = j.at("policy");
  rule.policy = policy == "wait" ? MissingPolicy::wait : policy == "ask" ? MissingPolicy::ask : MissingPolicy::fetch;
  rule.after_s = j.value("after_s", rule.after_s);
  rule.fetch_s = j.value("fetch_s", rule.fetch_s);
  rule.ask_text = j.value("ask_text", rule.ask_text);
  return rule;
}

class Checker {
 public:
  Checker(const std::string& file, const task::Task& task) : file_(file), task_(task) {}

  void problem(const std::string& pointer, const std::string& message) {
    diagnostics_.push_back(Diagnostic{file_, pointer, 0, 0, message});
  }
  void object(const std::string& id, const std::string& pointer, const Script& script) {
    if (!task_.scene.find_object(id))
      problem(pointer, "found \"" + id + "\", expected an object of initial_scene.json");
    else if (!script.objects.count(id))
      problem(pointer, "found \"" + id + "\", expected an object drawn by the script (under /objects)");
  }
  void region(const std::string& id, const std::string& pointer) {
    if (!task_.scene.find_region(id))
      problem(pointer, "found \"" + id + "\", expected a region of initial_scene.json");
  }
  void skill(const std::string& id, const std::string& pointer) {
    // The loader resolved instance_of (task/skill_resolver.hpp): an instance's program is its template's.
    const task::Skill* s = task_.find_skill(id);
    if (!s) problem(pointer, "found \"" + id + "\", expected a skill of robot_skills.json");
    else if (!s->program)
      problem(pointer, "skill \"" + id + "\" has no program (nor one through instance_of), expected one the twin's robot can run");
  }
  void step(const std::string& id, const std::string& pointer) {
    if (!task_.dag.find(id)) problem(pointer, "found \"" + id + "\", expected a node of task_dag.json");
  }
  void variables(const nlohmann::json& state, const std::string& pointer) {
    for (const auto& [name, value] : state.items()) {
      const task::Variable* v = task_.state.find(name);
      if (!v) {
        problem(pointer + "/" + name, "found \"" + name + "\", expected a variable of state_schema.json");
        continue;
      }
      const bool ok = v->type == task::VariableType::boolean   ? value.is_boolean()
                      : v->type == task::VariableType::integer ? value.is_number_integer()
                      : v->type == task::VariableType::number  ? value.is_number()
                                                               : value.is_string();
      if (!ok) problem(pointer + "/" + name, "found " + value.dump() + ", expected a " + task::to_string(v->type));
    }
  }
  // object -> {attribute: value}: each attribute declared in the object's initial
  // "attributes" of initial_scene.json, with a value of the same type.
  void attributes(const std::map<std::string, std::map<std::string, task::Value>>& attrs, const std::string& pointer) {
    for (const auto& [id, values] : attrs) {
      const task::Object* o = task_.scene.find_object(id);
      if (!o) {
        problem(pointer + "/" + id, "found \"" + id + "\", expected an object of initial_scene.json");
        continue;
      }
      for (const auto& [name, value] : values) {
        const auto declared = o->attributes.find(name);
        if (declared == o->attributes.end()) {
          std::string known;
          for (const auto& [a, v] : o->attributes) known += (known.empty() ? "" : ", ") + a;
          problem(pointer + "/" + id + "/" + name, "found \"" + name + "\", expected an attribute of \"" + id +
                                                       "\" in initial_scene.json (" + (known.empty() ? "it has none" : known) + ")");
          continue;
        }
        const task::ValueType want = task::type_of(declared->second), got = task::type_of(value);
        const bool numeric = (want == task::ValueType::number || want == task::ValueType::integer) &&
                             (got == task::ValueType::number || got == task::ValueType::integer);
        if (want != got && !(numeric && want == task::ValueType::number))
          problem(pointer + "/" + id + "/" + name, "found " + task::describe_value(value) + ", expected a " +
                                                       task::to_string(want) + " (its type in initial_scene.json)");
      }
    }
  }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::string file_;
  const task::Task& task_;
  std::vector<Diagnostic> diagnostics_;
};

void check_against_task(const Script& s, const nlohmann::json& doc, const task::Task& task, Checker& c) {
  c.region(s.work_region, "/work_region");
  for (const auto& [id, look] : s.regions) c.region(id, "/regions/" + id);
  for (const auto& [id, look] : s.objects) {
    if (!task.scene.find_object(id)) c.problem("/objects/" + id, "found \"" + id + "\", expected an object of initial_scene.json");
    for (const auto& [region, slot] : look.slots) c.region(region, "/objects/" + id + "/slots/" + region);
  }
  for (const auto& object : task.scene.objects) {
    if (!s.objects.count(object.id)) {
      c.problem("/objects", "has no \"" + object.id + "\", expected every object of initial_scene.json to be drawn");
      continue;
    }
    if (object.location != "unknown" && !s.objects.at(object.id).slots.count(object.location))
      c.problem("/objects/" + object.id + "/slots",
                "has no slot in \"" + object.location + "\", expected one where initial_scene.json puts it");
  }
  for (const auto& node : task.dag.nodes) {
    if (node.id == task.dag.start) continue;
    if (!s.steps.count(node.id)) c.problem("/steps", "has no \"" + node.id + "\", expected every DAG step but the start");
  }
  for (const auto& [id, step] : s.steps) {
    const std::string p = "/steps/" + id;
    c.step(id, p);
    if (id == task.dag.start) c.problem(p, "is the start node, expected only the steps after it");
    for (std::size_t i = 0; i < step.activity.touch.size(); ++i) c.object(step.activity.touch[i], p + "/touch/" + std::to_string(i), s);
    for (std::size_t i = 0; i < step.needs.size(); ++i) {
      c.object(step.needs[i], p + "/needs/" + std::to_string(i), s);
      if (s.objects.count(step.needs[i]) && !s.objects.at(step.needs[i]).slots.count(s.work_region))
        c.problem(p + "/needs/" + std::to_string(i), "\"" + step.needs[i] + "\" has no slot in the work region \"" +
                                                          s.work_region + "\", expected one to fetch it to");
    }
    for (const auto& [object, region] : step.activity.carry) {
      c.object(object, p + "/carry/" + object, s);
      c.region(region, p + "/carry/" + object);
      if (s.objects.count(object) && !s.objects.at(object).slots.count(region))
        c.problem(p + "/carry/" + object, "\"" + object + "\" has no slot in \"" + region + "\"");
    }
    c.variables(step.state, p + "/state");
    c.attributes(step.attributes, p + "/attributes");
    if (step.by_skill) c.skill(*step.by_skill, p + "/by_skill");
    if (step.fallback_after_s && !step.by_skill && step.done_when.empty())
      c.problem(p + "/fallback_after_s", "is given without by_skill or done_when, expected one of them with it");
    if (step.by_skill && !step.done_when.empty())
      c.problem(p + "/done_when", "is given with by_skill, expected one of them (a robot step completes when its skill succeeds)");
    for (const auto& [object, region] : step.done_when) {
      c.object(object, p + "/done_when/" + object, s);
      c.region(region, p + "/done_when/" + object);
      if (s.objects.count(object) && !s.objects.at(object).slots.count(region))
        c.problem(p + "/done_when/" + object, "\"" + object + "\" has no slot in \"" + region +
                                                  "\", expected one for the person to put it there");
    }
    if (!step.by_skill && !doc.at("steps").at(id).contains("duration_s"))
      c.problem(p, "has no duration_s, expected one for a step the human does");
  }
  for (std::size_t i = 0; i < s.initiatives.size(); ++i) {
    const std::string p = "/initiatives/" + std::to_string(i);
    c.step(s.initiatives[i].step, p + "/step");
    for (const auto& [object, region] : s.initiatives[i].carry) {
      c.object(object, p + "/carry/" + object, s);
      c.region(region, p + "/carry/" + object);
      if (s.objects.count(object) && !s.objects.at(object).slots.count(region))
        c.problem(p + "/carry/" + object, "\"" + object + "\" has no slot in \"" + region + "\"");
    }
  }
  for (std::size_t i = 0; i < s.interventions.size(); ++i) {
    const std::string p = "/interventions/" + std::to_string(i);
    c.skill(s.interventions[i].skill, p + "/skill");
    c.step(s.interventions[i].step, p + "/step");
  }
}

}  // namespace

const char* to_string(MissingPolicy policy) {
  switch (policy) {
    case MissingPolicy::wait: return "wait";
    case MissingPolicy::fetch: return "fetch";
    case MissingPolicy::ask: return "ask";
  }
  return "?";
}

const StepScript* Script::step(std::string_view id) const {
  auto it = steps.find(std::string(id));
  return it == steps.end() ? nullptr : &it->second;
}

const nlohmann::json& twin_script_schema() {
  static const nlohmann::json schema = nlohmann::json::parse(kSchema);
  return schema;
}

Script parse_script(const nlohmann::json& doc, const std::string& file, const task::Task& task) {
  static const aura::json::Schema schema = aura::json::Schema::compile(twin_script_schema());
  Checker c(file, task);
  const auto errors = schema.validate(doc);
  for (const auto& e : errors) c.problem(e.pointer, e.message);
  if (!errors.empty()) throw DiagnosticError(c.diagnostics());

  Script s;
  s.file = file;
  s.seed = doc.value("seed", std::uint64_t{1});
  s.tail_s = doc.value("tail_s", s.tail_s);
  s.stall_s = doc.value("stall_s", s.stall_s);
  s.emit_poses = doc.value("emit_poses", false);
  s.emit_attributes = doc.value("emit_attributes", false);
  if (doc.contains("keypoints")) {
    s.keypoints = parse_keypoints_script(doc["keypoints"]);
    for (std::size_t i = 0; i < s.keypoints->reaches.size(); ++i)
      c.skill(s.keypoints->reaches[i].skill, "/keypoints/reaches/" + std::to_string(i) + "/skill");
  }
  const auto& r = doc["render"];
  s.render = {r["width"], r["height"], r["fps"], vec2(r["base_px"]), r["px_per_m"]};
  s.work_region = doc["work_region"];
  for (const auto& [id, j] : doc["regions"].items()) s.regions[id] = {vec2(j["center_m"]), vec2(j["size_m"]), hsv(j["color_hsv"])};
  for (const auto& [id, j] : doc["objects"].items()) {
    ObjectLook look{j["shape"] == "box" ? Shape::box : Shape::circle, vec2(j["size_m"]), hsv(j["color_hsv"]), {}};
    for (const auto& [region, slot] : j["slots"].items()) look.slots[region] = vec2(slot);
    look.graspable = j.value("graspable", true);
    s.objects[id] = std::move(look);
  }
  const auto& h = doc["human"];
  s.human.shoulders = {vec2(h["shoulders_m"][0]), vec2(h["shoulders_m"][1])};
  s.human.rest = {vec2(h["rest_m"][0]), vec2(h["rest_m"][1])};
  s.human.color = hsv(h["color_hsv"]);
  s.human.arm_width_m = h.value("arm_width_m", s.human.arm_width_m);
  s.missing = missing_rule(doc["missing"]);
  for (const auto& [id, j] : doc["steps"].items()) {
    StepScript step;
    step.id = id;
    step.activity.duration_s = j.value("duration_s", 0.0);
    step.activity.jitter_s = j.value("jitter_s", 0.0);
    if (j.contains("touch")) step.activity.touch = j["touch"].get<std::vector<std::string>>();
    if (j.contains("carry")) step.activity.carry = j["carry"].get<std::map<std::string, std::string>>();
    if (j.contains("needs")) step.needs = j["needs"].get<std::vector<std::string>>();
    if (j.contains("missing")) step.missing = missing_rule(j["missing"]);
    if (j.contains("state")) step.state = j["state"];
    if (j.contains("attributes"))
      for (const auto& [object, values] : j["attributes"].items())
        for (const auto& [name, value] : values.items()) step.attributes[object][name] = *task::value_from_json(value);
    if (j.contains("by_skill")) step.by_skill = j["by_skill"].get<std::string>();
    if (j.contains("done_when")) step.done_when = j["done_when"].get<std::map<std::string, std::string>>();
    if (j.contains("done_when") && step.done_when.empty())
      c.problem("/steps/" + id + "/done_when", "is empty, expected at least one object -> region");
    if (j.contains("fallback_after_s")) step.fallback_after_s = j["fallback_after_s"].get<double>();
    if (step.activity.jitter_s > step.activity.duration_s)
      c.problem("/steps/" + id + "/jitter_s", "found " + std::to_string(step.activity.jitter_s) +
                                                  ", expected at most duration_s (a step cannot take negative time)");
    s.steps[id] = std::move(step);
  }
  if (doc.contains("initiatives"))
    for (const auto& j : doc["initiatives"])
      s.initiatives.push_back({j["step"], j["probability"], j.value("duration_s", 5.0),
                               j["carry"].get<std::map<std::string, std::string>>()});
  for (const auto& j : doc["interventions"])
    s.interventions.push_back({j["skill"], j["step"], j["at"] == "start" ? Anchor::start : Anchor::end, j.value("offset_s", 0.0),
                               j.value("parameters", nlohmann::json::object())});
  check_against_task(s, doc, task, c);
  if (!c.diagnostics().empty()) throw DiagnosticError(c.diagnostics());
  return s;
}

Script load_script(const task::Task& task, const std::optional<std::filesystem::path>& file) {
  const std::filesystem::path path = file ? *file : task.dir / "twin.json";
  std::vector<Diagnostic> problems;
  const auto text = aura::json::read_text_file(path, problems);
  if (!text)
    throw DiagnosticError({Diagnostic{path.string(), "", 0, 0,
                                      "cannot read the twin's performer script: " + problems.front().message +
                                          " (see docs/twin.md for its format)"}});
  return parse_script(aura::json::parse_text_or_throw(*text, path.string()), path.string(), task);
}

}  // namespace aura::twin
