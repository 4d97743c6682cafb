#include <catch2/catch.hpp>

#include "aura/task/workflow_config.hpp"

using aura::Diagnostic;
using aura::task::Kind;
using aura::task::parse_workflow_config;
using nlohmann::json;

namespace {

std::vector<std::string> messages(const std::vector<Diagnostic>& diagnostics) {
  std::vector<std::string> out;
  for (const auto& d : diagnostics) out.push_back(d.to_string());
  return out;
}

}  // namespace

TEST_CASE("workflow_config: every field is read, defaults fill the rest") {
  const json value = json::parse(R"({
    "monitors": [
      {"name": "intent", "plugin": "intent_vlm", "priority": 50, "slow": true, "every_n_frames": 30,
       "every_s": 2.0, "gate": "activity.active", "fatal_when_degraded": true, "step_states": true,
       "config": {"k": 1}},
      {"plugin": "gesture", "enabled": false, "x-note": "off for now"}
    ],
    "decision_engine": {"plugin": "hybrid_bt", "config": {"a": true}},
    "skill_executors": [{"name": "prog", "plugin": "prog"}],
    "loop": {"rate_hz": 15, "max_cycles": 100}
  })");
  std::vector<Diagnostic> diagnostics;
  const auto config = parse_workflow_config(value, "task_profile.json", "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  REQUIRE(config.monitors.size() == 2);
  const auto& intent = config.monitors[0];
  CHECK(intent.kind == Kind::monitor);
  CHECK(intent.name == "intent");
  CHECK(intent.plugin == "intent_vlm");
  CHECK(intent.priority == 50);
  CHECK(intent.slow == true);
  CHECK(intent.every_n_frames == 30);
  CHECK(intent.every_s == 2.0);
  CHECK(intent.gate == "activity.active");
  CHECK(intent.fatal_when_degraded);
  CHECK(intent.step_states);
  CHECK(intent.config == json{{"k", 1}});
  CHECK(intent.pointer == "/workflow_config/monitors/0");
  const auto& gesture = config.monitors[1];
  CHECK(gesture.name == "gesture");
  CHECK_FALSE(gesture.enabled);
  CHECK_FALSE(gesture.step_states);
  CHECK(gesture.config == json::object());
  CHECK_FALSE(gesture.slow.has_value());
  REQUIRE(config.decision_engine);
  CHECK(config.decision_engine->mode.empty());  // none named: the engine's own default
  CHECK(config.decision_engine->kind == Kind::decision_engine);
  CHECK(config.decision_engine->pointer == "/workflow_config/decision_engine");
  REQUIRE(config.skill_executors.size() == 1);
  CHECK(config.skill_executors[0].kind == Kind::skill_executor);
  CHECK(config.loop.rate_hz == 15.0);
  CHECK(config.loop.max_cycles == 100);

  const auto all = config.all();
  REQUIRE(all.size() == 4);
  CHECK(all[0]->name == "intent");
  CHECK(all[2]->name == "prog");
  CHECK(all[3]->name == "hybrid_bt");
}

TEST_CASE("workflow_config: mistakes are reported with file and pointer, all at once") {
  const json value = json::parse(R"({
    "monitors": [{"plugin": "intent", "slow": "yes", "colour": 1}, {"name": "x"}],
    "decision_engine": {"plugin": "Hybrid BT", "mode": "fast"},
    "skill_executors": [{"plugin": "prog", "every_s": 2}],
    "loop": {"rate_hz": 0}
  })");
  std::vector<Diagnostic> diagnostics;
  parse_workflow_config(value, "t/task_profile.json", "/workflow_config", diagnostics);
  CHECK(messages(diagnostics) ==
        std::vector<std::string>{
            "t/task_profile.json: /workflow_config/decision_engine/mode: found string \"fast\", expected one of "
            "\"hybrid\", \"bt-only\", \"llm-only\"",
            "t/task_profile.json: /workflow_config/decision_engine/plugin: found string \"Hybrid BT\", expected a "
            "string matching \"^[a-z0-9_]+$\"",
            "t/task_profile.json: /workflow_config/loop/rate_hz: found integer 0, expected more than 0",
            "t/task_profile.json: /workflow_config/monitors/0/colour: unknown field \"colour\" (allowed: config, "
            "enabled, every_n_frames, every_s, fatal_when_degraded, gate, isolation, max_evidence_hz, name, plugin, priority, safety_critical, "
            "slow, step_states, "
            "writes, names matching \"^x-\")",
            "t/task_profile.json: /workflow_config/monitors/0/slow: found string \"yes\", expected boolean",
            "t/task_profile.json: /workflow_config/monitors/1: missing required field \"plugin\"",
            "t/task_profile.json: /workflow_config/skill_executors/0/every_s: unknown field \"every_s\" (allowed: "
            "config, enabled, isolation, name, plugin, names matching \"^x-\")",
        });
}

TEST_CASE("workflow_config: instance names must be unique across kinds") {
  const json value = json::parse(R"({
    "monitors": [{"plugin": "intent"}, {"plugin": "intent"}],
    "skill_executors": [{"name": "intent", "plugin": "prog"}]
  })");
  std::vector<Diagnostic> diagnostics;
  parse_workflow_config(value, "p.json", "/workflow_config", diagnostics);
  CHECK(messages(diagnostics) ==
        std::vector<std::string>{
            "p.json: /workflow_config/monitors/1/plugin: found instance name \"intent\" again (first at "
            "/workflow_config/monitors/0), expected unique instance names; give one of them a \"name\"",
            "p.json: /workflow_config/skill_executors/0/name: found instance name \"intent\" again (first at "
            "/workflow_config/monitors/0), expected unique instance names; give one of them a \"name\""});
}

TEST_CASE("workflow_config: not an object") {
  std::vector<Diagnostic> diagnostics;
  parse_workflow_config(json::array(), "p.json", "/workflow_config", diagnostics);
  CHECK(messages(diagnostics) == std::vector<std::string>{"p.json: /workflow_config: found array, expected object"});
}

TEST_CASE("workflow_config: the evidence rate and the outputs' limits, with their defaults") {
  std::vector<Diagnostic> diagnostics;
  const auto defaults = parse_workflow_config(json::parse(R"({"monitors": [{"plugin": "a"}]})"), "p.json",
                                              "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  CHECK(defaults.monitors[0].max_evidence_hz == aura::task::kDefaultMaxEvidenceHz);
  CHECK(aura::task::kDefaultMaxEvidenceHz == 1000.0);
  CHECK(defaults.outputs.sync_every_s == 1.0);
  CHECK(defaults.outputs.evidence_max_mb == 512.0);

  const auto set = parse_workflow_config(
      json::parse(R"({"monitors": [{"plugin": "a", "max_evidence_hz": 0}, {"plugin": "b", "max_evidence_hz": 50.5}],
                     "outputs": {"sync_every_s": 0.25, "evidence_max_mb": 8}})"),
      "p.json", "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  CHECK(set.monitors[0].max_evidence_hz == 0.0);  // no limit
  CHECK(set.monitors[1].max_evidence_hz == 50.5);
  CHECK(set.outputs.sync_every_s == 0.25);
  CHECK(set.outputs.evidence_max_mb == 8.0);

  for (const char* bad : {R"({"monitors": [{"plugin": "a", "max_evidence_hz": -1}]})",
                          R"({"monitors": [{"plugin": "a", "max_evidence_hz": "fast"}]})",
                          R"({"outputs": {"sync_every_s": 0}})", R"({"outputs": {"evidence_max_mb": 0}})",
                          R"({"outputs": {"evidence_max_gb": 1}})"}) {
    INFO(bad);
    std::vector<Diagnostic> refused;
    parse_workflow_config(json::parse(bad), "p.json", "/workflow_config", refused);
    REQUIRE(refused.size() == 1);
    const std::string text = refused[0].to_string();
    CHECK((text.find("/workflow_config/monitors/0/max_evidence_hz") != std::string::npos ||
           text.find("/workflow_config/outputs") != std::string::npos));
  }
}

TEST_CASE("workflow_config: a monitor's isolation and safety_critical, as a string or an object") {
  const json value = json::parse(R"({"monitors": [
    {"name": "a", "plugin": "p"},
    {"name": "b", "plugin": "p", "isolation": "process", "safety_critical": true},
    {"name": "c", "plugin": "p", "isolation": {"mode": "process", "deadline_s": 0.25, "max_restarts": 1,
                                               "restart_backoff_s": 2, "memory_limit_mb": 64}}
  ]})");
  std::vector<Diagnostic> diagnostics;
  const auto config = parse_workflow_config(value, "task_profile.json", "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  CHECK_FALSE(config.monitors[0].isolation.process);
  CHECK_FALSE(config.monitors[0].safety_critical);
  CHECK(config.monitors[1].isolation.process);
  CHECK(config.monitors[1].isolation.deadline_s == 5.0);
  CHECK(config.monitors[1].isolation.max_restarts == 3);
  CHECK_FALSE(config.monitors[1].isolation.memory_limit_mb);
  CHECK(config.monitors[1].safety_critical);
  const auto& c = config.monitors[2].isolation;
  CHECK(c.process);
  CHECK(c.deadline_s == 0.25);
  CHECK(c.max_restarts == 1);
  CHECK(c.restart_backoff_s == 2.0);
  CHECK(c.memory_limit_mb == 64.0);

  for (const char* bad : {R"({"monitors": [{"plugin": "p", "isolation": "thread"}]})",
                          R"({"monitors": [{"plugin": "p", "isolation": {"deadline_s": 1}}]})",
                          R"({"monitors": [{"plugin": "p", "isolation": {"mode": "process", "deadline_s": 0}}]})"}) {
    INFO(bad);
    std::vector<Diagnostic> errors;
    parse_workflow_config(json::parse(bad), "task_profile.json", "/workflow_config", errors);
    REQUIRE_FALSE(errors.empty());
    CHECK(messages(errors)[0].find("/workflow_config/monitors/0/isolation") != std::string::npos);
  }
}

TEST_CASE("workflow_config: a skill executor's and the decision engine's isolation") {
  const json value = json::parse(R"({
    "skill_executors": [{"name": "prog", "plugin": "prog", "isolation": {"mode": "process", "deadline_s": 2}},
                        {"name": "other", "plugin": "p"}],
    "decision_engine": {"plugin": "hybrid_bt", "isolation": "process"}})");
  std::vector<Diagnostic> diagnostics;
  const auto config = parse_workflow_config(value, "task_profile.json", "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  CHECK(config.skill_executors[0].isolation.process);
  CHECK(config.skill_executors[0].isolation.deadline_s == 2.0);
  CHECK_FALSE(config.skill_executors[1].isolation.process);
  REQUIRE(config.decision_engine);
  CHECK(config.decision_engine->isolation.process);
  std::vector<Diagnostic> errors;
  parse_workflow_config(json::parse(R"({"decision_engine": {"plugin": "p", "isolation": {"mode": "fork"}}})"),
                        "task_profile.json", "/workflow_config", errors);
  REQUIRE_FALSE(errors.empty());
  CHECK(messages(errors)[0].find("/workflow_config/decision_engine/isolation") != std::string::npos);
}

TEST_CASE("workflow_config: voice and dialogue, their defaults and their mistakes") {
  std::vector<Diagnostic> diagnostics;
  const auto none = parse_workflow_config(json::object(), "task_profile.json", "/workflow_config", diagnostics);
  CHECK_FALSE(none.voice.enabled);  // no section: silent
  CHECK(none.dialogue.timeout_s == 20.0);
  CHECK(none.dialogue.on_timeout == "wait");
  const auto given = parse_workflow_config(
      json::parse(R"({"voice": {"voice": "en+f3", "rate_wpm": 200, "output": "wav"}, "dialogue": {"timeout_s": 5, "on_timeout": "go_home"}})"),
      "task_profile.json", "/workflow_config", diagnostics);
  REQUIRE(diagnostics.empty());
  CHECK(given.voice.enabled);
  CHECK(given.voice.voice == "en+f3");
  CHECK(given.voice.rate_wpm == 200);
  CHECK(given.voice.output == "wav");
  CHECK(given.voice.device == "default");
  CHECK(given.dialogue.timeout_s == 5.0);
  CHECK(given.dialogue.on_timeout == "go_home");
  parse_workflow_config(json::parse(R"({"voice": {"rate_wpm": 20, "output": "speaker", "volume": 3}, "dialogue": {"timeout_s": 0}})"),
                        "task_profile.json", "/workflow_config", diagnostics);
  const auto text = messages(diagnostics);
  const auto has = [&text](const std::string& what) {
    for (const auto& m : text)
      if (m.find(what) != std::string::npos) return true;
    return false;
  };
  INFO(Catch::Detail::stringify(text));
  CHECK(has("task_profile.json: /workflow_config/voice/rate_wpm"));
  CHECK(has("/workflow_config/voice/output"));
  CHECK(has("/workflow_config/voice"));
  CHECK(has("/workflow_config/dialogue/timeout_s"));
}
