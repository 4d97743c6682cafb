// Parsing of task_profile.json's "workflow_config": a JSON Schema check for shape and
// types (so messages read like every other loader's), then extraction and the checks a
// schema cannot express (unique instance names).
#include "aura/task/workflow_config.hpp"

#include <map>
#include <utility>

#include "aura/json/schema.hpp"

namespace aura::task {
namespace {

using nlohmann::json;

const char* const kSchemaText = R"({
  "$defs": {
    "instance_name": {"type": "string", "pattern": "^[A-Za-z0-9_.-]+$"},
    "plugin_name": {"type": "string", "pattern": "^[a-z0-9_]+$"},
    "isolation": {"oneOf": [
      {"enum": ["none", "process"]},
      {"type": "object",
       "properties": {
         "mode": {"enum": ["none", "process"]},
         "deadline_s": {"type": "number", "exclusiveMinimum": 0},
         "max_restarts": {"type": "integer", "minimum": 0, "maximum": 1000},
         "restart_backoff_s": {"type": "number", "minimum": 0, "maximum": 3600},
         "memory_limit_mb": {"type": "number", "exclusiveMinimum": 0}
       },
       "required": ["mode"],
       "additionalProperties": false}
    ]},
    "monitor": {
      "type": "object",
      "properties": {
        "name": {"$ref": "#/$defs/instance_name"},
        "plugin": {"$ref": "#/$defs/plugin_name"},
        "enabled": {"type": "boolean"},
        "config": {"type": "object"},
        "priority": {"type": "integer"},
        "slow": {"type": "boolean"},
        "every_n_frames": {"type": "integer", "minimum": 1},
        "every_s": {"type": "number", "exclusiveMinimum": 0},
        "gate": {"type": "string", "minLength": 1},
        "fatal_when_degraded": {"type": "boolean"},
        "safety_critical": {"type": "boolean"},
        "isolation": {"$ref": "#/$defs/isolation"},
        "step_states": {"type": "boolean"},
        "writes": {"type": "array", "uniqueItems": true, "items": {"type": "string", "minLength": 1}},
        "max_evidence_hz": {"type": "number", "minimum": 0, "maximum": 1000000}
      },
      "patternProperties": {"^x-": true},
      "required": ["plugin"],
      "additionalProperties": false
    },
    "skill_executor": {
      "type": "object",
      "properties": {
        "name": {"$ref": "#/$defs/instance_name"},
        "plugin": {"$ref": "#/$defs/plugin_name"},
        "enabled": {"type": "boolean"},
        "config": {"type": "object"},
        "isolation": {"$ref": "#/$defs/isolation"}
      },
      "patternProperties": {"^x-": true},
      "required": ["plugin"],
      "additionalProperties": false
    },
    "decision_engine": {
      "type": "object",
      "properties": {
        "name": {"$ref": "#/$defs/instance_name"},
        "plugin": {"$ref": "#/$defs/plugin_name"},
        "enabled": {"type": "boolean"},
        "config": {"type": "object"},
        "mode": {"enum": ["hybrid", "bt-only", "llm-only"]},
        "isolation": {"$ref": "#/$defs/isolation"}
      },
      "patternProperties": {"^x-": true},
      "required": ["plugin"],
      "additionalProperties": false
    }
  },
  "type": "object",
  "properties": {
    "monitors": {"type": "array", "items": {"$ref": "#/$defs/monitor"}},
    "decision_engine": {"$ref": "#/$defs/decision_engine"},
    "skill_executors": {"type": "array", "items": {"$ref": "#/$defs/skill_executor"}},
    "loop": {
      "type": "object",
      "properties": {
        "rate_hz": {"type": "number", "exclusiveMinimum": 0},
        "max_cycles": {"type": "integer", "minimum": 0},
        "watchdog_s": {"type": "number", "minimum": 0},
        "monitor_deadline_s": {"type": "number", "exclusiveMinimum": 0}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    },
    "outputs": {
      "type": "object",
      "properties": {
        "sync_every_s": {"type": "number", "minimum": 0.01, "maximum": 3600},
        "evidence_max_mb": {"type": "number", "exclusiveMinimum": 0, "maximum": 1048576}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    },
    "voice": {
      "type": "object",
      "properties": {
        "enabled": {"type": "boolean"},
        "voice": {"type": "string", "minLength": 1},
        "rate_wpm": {"type": "integer", "minimum": 80, "maximum": 450},
        "output": {"enum": ["alsa", "wav", "none"]},
        "device": {"type": "string", "minLength": 1},
        "alsa_config": {"type": "string", "minLength": 1}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    },
    "dialogue": {
      "type": "object",
      "properties": {
        "timeout_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 3600},
        "on_timeout": {"type": "string", "minLength": 1}
      },
      "patternProperties": {"^x-": true},
      "additionalProperties": false
    }
  },
  "patternProperties": {"^x-": true},
  "additionalProperties": false
})";

const aura::json::Schema& compiled_schema() {
  static const aura::json::Schema schema = aura::json::Schema::compile(workflow_config_schema());
  return schema;
}

// "isolation": the string, or the object (already valid against the schema).
Isolation parse_isolation(const json& value) {
  Isolation out;
  if (value.is_string()) {
    out.process = value.get<std::string>() == "process";
    return out;
  }
  out.process = value.at("mode").get<std::string>() == "process";
  out.deadline_s = value.value("deadline_s", out.deadline_s);
  out.max_restarts = value.value("max_restarts", out.max_restarts);
  out.restart_backoff_s = value.value("restart_backoff_s", out.restart_backoff_s);
  if (auto it = value.find("memory_limit_mb"); it != value.end()) out.memory_limit_mb = it->get<double>();
  return out;
}

PluginUse parse_use(Kind kind, const json& entry, const std::string& pointer) {
  PluginUse use;
  use.kind = kind;
  use.pointer = pointer;
  use.plugin = entry.at("plugin").get<std::string>();
  use.name = entry.value("name", use.plugin);
  use.enabled = entry.value("enabled", true);
  if (auto it = entry.find("config"); it != entry.end()) use.config = *it;
  if (auto it = entry.find("isolation"); it != entry.end()) use.isolation = parse_isolation(*it);
  if (kind == Kind::monitor) {
    use.priority = entry.value("priority", 0);
    if (entry.contains("slow")) use.slow = entry.at("slow").get<bool>();
    if (entry.contains("every_n_frames")) use.every_n_frames = entry.at("every_n_frames").get<int>();
    if (entry.contains("every_s")) use.every_s = entry.at("every_s").get<double>();
    if (entry.contains("gate")) use.gate = entry.at("gate").get<std::string>();
    use.fatal_when_degraded = entry.value("fatal_when_degraded", false);
    use.safety_critical = entry.value("safety_critical", false);
    use.step_states = entry.value("step_states", false);
    if (auto it = entry.find("writes"); it != entry.end()) use.writes = it->get<std::vector<std::string>>();
    use.max_evidence_hz = entry.value("max_evidence_hz", kDefaultMaxEvidenceHz);
  }
  if (kind == Kind::decision_engine) use.mode = entry.value("mode", std::string());
  return use;
}

}  // namespace

const char* to_string(Kind kind) {
  switch (kind) {
    case Kind::monitor:
      return "monitor";
    case Kind::skill_executor:
      return "skill_executor";
    case Kind::decision_engine:
      return "decision_engine";
  }
  return "unknown";
}

std::vector<const PluginUse*> WorkflowConfig::all() const {
  std::vector<const PluginUse*> out;
  for (const auto& m : monitors) out.push_back(&m);
  for (const auto& e : skill_executors) out.push_back(&e);
  if (decision_engine) out.push_back(&*decision_engine);
  return out;
}

const nlohmann::json& workflow_config_schema() {
  static const nlohmann::json schema = nlohmann::json::parse(kSchemaText);
  return schema;
}

WorkflowConfig parse_workflow_config(const nlohmann::json& value, const std::string& file,
                                     const std::string& pointer, std::vector<Diagnostic>& out) {
  WorkflowConfig config;
  const auto errors = compiled_schema().validate(value);
  if (!errors.empty()) {
    for (const auto& e : errors) out.push_back(Diagnostic{file, pointer + e.pointer, 0, 0, e.message});
    return config;
  }

  if (auto it = value.find("monitors"); it != value.end()) {
    for (std::size_t i = 0; i < it->size(); ++i) {
      config.monitors.push_back(parse_use(Kind::monitor, (*it)[i], pointer + "/monitors/" + std::to_string(i)));
    }
  }
  if (auto it = value.find("skill_executors"); it != value.end()) {
    for (std::size_t i = 0; i < it->size(); ++i) {
      config.skill_executors.push_back(
          parse_use(Kind::skill_executor, (*it)[i], pointer + "/skill_executors/" + std::to_string(i)));
    }
  }
  if (auto it = value.find("decision_engine"); it != value.end()) {
    config.decision_engine = parse_use(Kind::decision_engine, *it, pointer + "/decision_engine");
  }
  if (auto it = value.find("loop"); it != value.end()) {
    config.loop.rate_hz = it->value("rate_hz", config.loop.rate_hz);
    config.loop.max_cycles = it->value("max_cycles", config.loop.max_cycles);
    if (auto w = it->find("watchdog_s"); w != it->end() && w->is_number()) config.loop.watchdog_s = w->get<double>();
    if (auto d = it->find("monitor_deadline_s"); d != it->end() && d->is_number())
      config.loop.monitor_deadline_s = d->get<double>();
  }
  if (auto it = value.find("outputs"); it != value.end()) {
    config.outputs.sync_every_s = it->value("sync_every_s", config.outputs.sync_every_s);
    config.outputs.evidence_max_mb = it->value("evidence_max_mb", config.outputs.evidence_max_mb);
  }
  if (auto it = value.find("voice"); it != value.end()) {
    VoiceConfig& v = config.voice;
    v.enabled = it->value("enabled", true);
    v.voice = it->value("voice", v.voice);
    v.rate_wpm = it->value("rate_wpm", v.rate_wpm);
    v.output = it->value("output", v.output);
    v.device = it->value("device", v.device);
    if (it->contains("alsa_config")) v.alsa_config = (*it)["alsa_config"].get<std::string>();
  }
  if (auto it = value.find("dialogue"); it != value.end()) {
    config.dialogue.timeout_s = it->value("timeout_s", config.dialogue.timeout_s);
    config.dialogue.on_timeout = it->value("on_timeout", config.dialogue.on_timeout);
  }

  std::map<std::string, std::string> first_use;  // instance name -> pointer of its first use
  for (const PluginUse* use : config.all()) {
    auto [it, inserted] = first_use.emplace(use->name, use->pointer);
    if (!inserted) {
      out.push_back(Diagnostic{file, use->pointer + (use->name == use->plugin ? "/plugin" : "/name"), 0, 0,
                               "found instance name \"" + use->name + "\" again (first at " + it->second +
                                   "), expected unique instance names; give one of them a \"name\""});
    }
  }
  return config;
}

}  // namespace aura::task
