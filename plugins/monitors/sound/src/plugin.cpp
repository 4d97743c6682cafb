// The sound monitor plugin: a source event {"type": "speech", "wav": PATH} (an episode's
// recorded speech; a relative PATH is read from the run's source folder) is recognized
// against the task's command grammar and becomes an utterance event the engine's
// utterance rules match: {"type": "utterance", "text": ..., "confidence": ...,
// "skill": ..., "item": ...} (skill and item when the text maps to a command).
#include <filesystem>
#include <string>
#include <vector>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/json/parse.hpp"
#include "aura/sound/speech.hpp"
#include "aura/task/loader.hpp"

namespace aura::sound {
namespace {

task::Task load(const sdk::Host& host) {
  try {
    return task::load_task_from_read_task(host.read_task());
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("sound: ") + e.what());
  }
}

// The run's source folder (an episode), when the host says.
std::filesystem::path source_dir(const sdk::Host& host) {
  const auto run = host.read_run();
  if (!run) return {};
  const nlohmann::json j = nlohmann::json::parse(*run, nullptr, false);
  if (!j.is_object() || !j.contains("source") || !j["source"].is_object()) return {};
  const auto& location = j["source"].value("location", nlohmann::json());
  if (!location.is_string()) return {};
  const std::filesystem::path source = location.get<std::string>();
  return std::filesystem::is_directory(source) ? source : source.parent_path();
}

}  // namespace

class SoundPlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "sound";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Spoken commands (PocketSphinx, grammar from the skill catalog and object names) as utterance events";
  static constexpr const char* kConfigSchema = R"({"type": "object", "additionalProperties": false, "properties": {}})";

  SoundPlugin(sdk::Host host, std::string_view) : Monitor(host), task_(load(host)), recognizer_(task_), dir_(source_dir(host)) {}

  void on_frame(const sdk::Frame&) override {}

  void on_event(std::string_view event_json) override {
    std::vector<Diagnostic> ignored;
    const auto event = json::parse_text(event_json, "event", ignored);
    if (!event || !event->is_object() || event->value("type", std::string()) != "speech") return;
    if (!event->contains("wav") || !(*event)["wav"].is_string()) {
      host().warn("sound: dropped a speech event: /wav: expected the path of a WAV file");
      return;
    }
    std::filesystem::path wav = (*event)["wav"].get<std::string>();
    if (wav.is_relative() && !dir_.empty()) wav = dir_ / wav;
    try {
      const Recognition r = recognizer_.recognize(read_wav_16k(wav));
      nlohmann::json utterance = {{"type", "utterance"}, {"text", r.text}, {"confidence", r.confidence}};
      if (r.command) {
        utterance["skill"] = r.command->skill;
        utterance["item"] = r.command->object;
      }
      host().info("sound: heard \"" + r.text + "\"");
      if (!r.text.empty()) host().emit_evidence(nlohmann::json{{"events", {utterance}}}.dump());
    } catch (const SoundError& e) {
      host().warn(std::string("sound: ") + e.what());
    }
  }

 private:
  task::Task task_;
  Recognizer recognizer_;
  std::filesystem::path dir_;
};

}  // namespace aura::sound

AURA_PLUGIN(aura::sound::SoundPlugin)
