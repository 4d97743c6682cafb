// The study file: its schema, and the parse into aura::eval::Study (aura/eval/study.hpp).
#include "aura/eval/study.hpp"

#include <filesystem>
#include <set>

#include <spdlog/fmt/fmt.h>

#include "aura/eval/track.hpp"
#include "aura/json/diagnostic.hpp"
#include "aura/json/schema.hpp"

namespace aura::eval {

namespace fs = std::filesystem;

const char* to_string(IntentSource source) {
  switch (source) {
    case IntentSource::perception: return "perception";
    case IntentSource::noisy: return "noisy";
    case IntentSource::oracle: return "oracle";
    case IntentSource::model: return "model";
  }
  return "?";
}

const char* to_string(Memory memory) {
  switch (memory) {
    case Memory::none: return "none";
    case Memory::self: return "self";
    case Memory::ground_truth: return "ground_truth";
  }
  return "?";
}

const char* const kStudySchema = R"schema({
  "type": "object",
  "additionalProperties": false,
  "required": ["format", "episodes", "tables"],
  "properties": {
    "format": {"const": "aura-study/1"},
    "title": {"type": "string"},
    "episodes": {"type": "array", "minItems": 1, "maxItems": 64, "items": {
      "type": "object", "additionalProperties": false, "required": ["name", "task", "source"],
      "properties": {
        "name": {"type": "string", "pattern": "^[A-Za-z0-9_.-]+$", "maxLength": 64},
        "task": {"type": "string", "minLength": 1},
        "source": {"type": "string", "minLength": 1},
        "set": {"type": "array", "items": {"type": "string", "pattern": "^[^=]+=.*$"}}}}},
    "noisy": {"type": "object"},
    "tables": {"type": "array", "minItems": 1, "maxItems": 16, "items": {
      "type": "object", "additionalProperties": false, "required": ["name", "kind", "intent"],
      "properties": {
        "name": {"type": "string", "pattern": "^[A-Za-z0-9_.-]+$", "maxLength": 64},
        "title": {"type": "string"},
        "kind": {"enum": ["ablation", "latency"]},
        "intent": {"type": "array", "minItems": 1, "uniqueItems": true,
                   "items": {"enum": ["perception", "noisy", "oracle", "model"]}},
        "previous_state": {"type": "array", "minItems": 1, "uniqueItems": true,
                           "items": {"enum": ["none", "self", "ground_truth"]}},
        "perception": {"type": "array", "minItems": 1, "uniqueItems": true, "items": {"type": "boolean"}},
        "latency_s": {"type": "array", "minItems": 1, "maxItems": 32, "uniqueItems": true,
                      "items": {"type": "number", "minimum": 0, "maximum": 600}},
        "plot": {"type": "string", "pattern": "^[A-Za-z0-9_.-]+\\.png$"}}}}
  }
})schema";

namespace {

const json::Schema& study_schema() {
  static const json::Schema schema = json::Schema::compile(nlohmann::json::parse(kStudySchema));
  return schema;
}

std::string resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  return (p.is_absolute() || base_dir.empty() ? p : fs::path(base_dir) / p).lexically_normal().string();
}

IntentSource intent_of(const std::string& s) {
  if (s == "noisy") return IntentSource::noisy;
  if (s == "oracle") return IntentSource::oracle;
  if (s == "model") return IntentSource::model;
  return IntentSource::perception;
}

Memory memory_of(const std::string& s) {
  if (s == "self") return Memory::self;
  if (s == "ground_truth") return Memory::ground_truth;
  return Memory::none;
}

// What the schema cannot say: unique names, and which fields go with which kind.
void check_rules(const nlohmann::json& d, const std::string& file, std::vector<Diagnostic>& out) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < d["episodes"].size(); ++i)
    if (!names.insert(d["episodes"][i]["name"].get<std::string>()).second)
      out.push_back({file, fmt::format("/episodes/{}/name", i), 0, 0,
                     fmt::format("found \"{}\" again, expected a unique name", d["episodes"][i]["name"].get<std::string>())});
  names.clear();
  for (std::size_t i = 0; i < d["tables"].size(); ++i) {
    const auto& t = d["tables"][i];
    const std::string at = fmt::format("/tables/{}", i);
    if (!names.insert(t["name"].get<std::string>()).second)
      out.push_back({file, at + "/name", 0, 0,
                     fmt::format("found \"{}\" again, expected a unique name", t["name"].get<std::string>())});
    const bool latency = t["kind"] == "latency";
    if (latency && !t.contains("latency_s"))
      out.push_back({file, at + "/latency_s", 0, 0, "missing, expected the latencies (seconds) of a latency table"});
    for (const char* key : {"previous_state", "perception"})
      if (latency && t.contains(key))
        out.push_back({file, fmt::format("{}/{}", at, key), 0, 0, "found on a latency table, expected it only on an ablation table"});
    for (const char* key : {"latency_s", "plot"})
      if (!latency && t.contains(key))
        out.push_back({file, fmt::format("{}/{}", at, key), 0, 0, "found on an ablation table, expected it only on a latency table"});
  }
}

StudyTable parse_table(const nlohmann::json& t) {
  StudyTable table;
  table.kind = t["kind"] == "latency" ? StudyTable::Kind::latency : StudyTable::Kind::ablation;
  table.name = t["name"].get<std::string>();
  table.title = t.value("title", table.name);
  for (const auto& s : t["intent"]) table.intent.push_back(intent_of(s.get<std::string>()));
  if (t.contains("previous_state")) {
    table.previous_state.clear();
    for (const auto& s : t["previous_state"]) table.previous_state.push_back(memory_of(s.get<std::string>()));
  }
  if (t.contains("perception")) {
    table.perception.clear();
    for (const auto& b : t["perception"]) table.perception.push_back(b.get<bool>());
  }
  if (t.contains("latency_s"))
    for (const auto& l : t["latency_s"]) table.latency_s.push_back(l.get<double>());
  table.plot = t.value("plot", std::string());
  return table;
}

}  // namespace

Study parse_study(const nlohmann::json& d, const std::string& file, const std::string& base_dir) {
  std::vector<Diagnostic> out;
  for (const auto& e : study_schema().validate(d)) out.push_back({file, e.pointer, 0, 0, e.message});
  if (out.empty()) check_rules(d, file, out);
  if (!out.empty()) throw DiagnosticError(std::move(out));
  Study study;
  study.file = file;
  study.title = d.value("title", std::string("Study"));
  for (const auto& e : d["episodes"]) {
    StudyEpisode episode{e["name"].get<std::string>(), resolve(e["task"].get<std::string>(), base_dir),
                         resolve(e["source"].get<std::string>(), base_dir), {}};
    if (e.contains("set")) episode.set = e["set"].get<std::vector<std::string>>();
    study.episodes.push_back(std::move(episode));
  }
  if (d.contains("noisy")) study.noisy = d["noisy"];
  for (const auto& t : d["tables"]) study.tables.push_back(parse_table(t));
  return study;
}

Study load_study(const std::string& path) {
  const std::string base = fs::path(path).parent_path().string();
  return parse_study(parse_json_text(read_text_file(path), path), path, base);
}

}  // namespace aura::eval
