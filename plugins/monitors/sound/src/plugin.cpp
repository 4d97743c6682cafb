// The sound monitor plugin. Three inputs take one path (auraplug/sound/interpret.hpp):
//  - a source event {"type": "speech", "wav": PATH} (an episode's recorded speech; a
//    relative PATH is read from the run's source folder), recognised by PocketSphinx (or,
//    with "recognizer": {"audio_llm": ...}, by an audio model: auraplug/sound/audio_llm.hpp);
//  - the microphone ("input": {"alsa": {...}}), cut into utterances on a capture thread
//    and recognised there;
//  - typed text: the runtime's {"type": "typed_utterance", "text": ..., "channel": ...}
//    (POST /api/utterance, aura-host --stdin), confidence 1.
// What was heard since the last frame is written once per cycle, in on_frame, as one patch:
// a command or unmapped text is an utterance event {"type": "utterance", "text",
// "confidence", "channel"[, "skill", "item"]}; a context statement is a context_statement
// event plus objects.<id>.location; extensions.sound holds the count and the last one.
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"
#include "aura/json/parse.hpp"
#include "auraplug/sound/audio_llm.hpp"
#include "auraplug/sound/echo.hpp"
#include "auraplug/sound/speech.hpp"
#include "auraplug/support/json.hpp"
#include "auraplug/support/run.hpp"
#include "auraplug/support/task.hpp"
#ifdef AURA_SOUND_ALSA
#include "auraplug/sound/alsa_capture.hpp"
#endif

namespace aura::sound {
namespace {

struct Heard {
  std::string text;
  double confidence = 1.0;
  std::string channel;  // speech, microphone, or where typed text came from (api, stdin, ...)
  Meaning meaning;
  double t = 0.0;
};

constexpr std::size_t kMaxPending = 64;  // heard between two frames; more are dropped

}  // namespace

class SoundPlugin final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "sound";
  static constexpr const char* kVersion = "1.1.0";
  static constexpr const char* kDescription =
      "Spoken and typed commands and context statements (PocketSphinx, grammar from the skill catalog and the scene) "
      "as utterance events and object locations";
  static constexpr const char* kConfigSchema = R"({"type": "object", "additionalProperties": false, "properties": {
    "recognizer": {"oneOf": [{"const": "pocketsphinx"}, {"type": "object", "additionalProperties": false, "required": ["audio_llm"],
      "properties": {"audio_llm": {"type": "object", "additionalProperties": false, "required": ["endpoint"], "properties": {
        "endpoint": {"type": "string", "minLength": 1}, "prompt": {"type": "string", "minLength": 1}}}}}]},
    "input": {"type": "object", "additionalProperties": false, "properties": {
      "alsa": {"type": "object", "additionalProperties": false, "properties": {
        "device": {"type": "string", "minLength": 1},
        "config_file": {"type": "string", "minLength": 1},
        "threshold_dbfs": {"type": "number", "minimum": -100, "maximum": 0},
        "min_speech_s": {"type": "number", "minimum": 0},
        "trailing_silence_s": {"type": "number", "minimum": 0.02},
        "max_utterance_s": {"type": "number", "minimum": 0.5}}}}},
    "echo": {"type": "object", "additionalProperties": false, "properties": {
      "suppress": {"type": "boolean"},
      "tail_s": {"type": "number", "minimum": 0, "maximum": 10},
      "window_s": {"type": "number", "minimum": 0, "maximum": 600}}}}})";

  SoundPlugin(sdk::Host host, std::string_view config_json)
      : Monitor(host),
        task_(support::load_task(host, kName)),
        recognizer_(task_),
        run_(support::read_run_if_any(host, kName).value_or(nlohmann::json::object())),
        dir_(support::source_dir(run_)),
        echo_(echo_config(config_json)) {
    const nlohmann::json config = support::parse_object_or_throw(config_json, kName, "config");
    if (config.contains("input") && config["input"].contains("alsa")) open_alsa(config["input"]["alsa"]);
    try {
      if (auto llm = parse_recognizer(config))
        audio_llm_.emplace(std::move(*llm), recognizer_.grammar(),
                           [this](const std::string& request) { return this->host().model_chat(request); });
    } catch (const SoundError& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("sound: ") + e.what());
    }
  }

  void start() override {
#ifdef AURA_SOUND_ALSA
    if (capture_) capture_->start();
#endif
  }
  void stop() override {
#ifdef AURA_SOUND_ALSA
    if (capture_) capture_->stop();
#endif
  }

  void on_frame(const sdk::Frame&) override { flush(); }

  // Typed text (REST, stdin) comes here as typed_utterance events and is interpreted like
  // recognised speech.
  // "typed_input" is a 1.2 capability: older hosts refuse the key.
  static constexpr std::uint32_t kAbiMinor = 2;
  std::string capabilities() const override { return R"({"typed_input": true})"; }

  void on_event(std::string_view event_json) override {
    std::vector<Diagnostic> ignored;
    const auto event = json::parse_text(event_json, "event", ignored);
    if (!event || !event->is_object()) return;
    const std::string type = event->value("type", std::string());
    if (type == "typed_utterance") typed(*event);
    else if (type == "speech") speech(*event);
    else if (type == "robot_speech") echo_.robot_started(event->value("text", std::string()), now());
    else if (type == "robot_speech_end") echo_.robot_ended(now());
  }

 private:
  void typed(const nlohmann::json& event) {
    if (!event.contains("text") || !event["text"].is_string()) {
      host().warn("sound: dropped a typed utterance: /text: expected a string");
      return;
    }
    const std::string text = event["text"].get<std::string>();
    const std::string channel = event.contains("channel") && event["channel"].is_string() ? event["channel"].get<std::string>() : "typed";
    host().info("sound: typed (" + channel + ") \"" + text + "\"");
    add({text, 1.0, channel, interpret(recognizer_.grammar(), text), now()});
  }

  void speech(const nlohmann::json& event) {
    if (!event.contains("wav") || !event["wav"].is_string()) {
      host().warn("sound: dropped a speech event: /wav: expected the path of a WAV file");
      return;
    }
    std::filesystem::path wav = event["wav"].get<std::string>();
    if (wav.is_relative() && !dir_.empty()) wav = dir_ / wav;
    try {
      hear(read_wav_16k(wav), "speech");
    } catch (const SoundError& e) {
      host().warn(std::string("sound: ") + e.what());
    }
  }

  void hear(const std::vector<std::int16_t>& pcm, const std::string& source) {
    Recognition r;
    if (audio_llm_) {
      try {
        r = audio_llm_->recognize(pcm);
      } catch (const SoundError& e) {
        host().warn(std::string("sound: ") + e.what());
        return;
      }
    } else {
      std::lock_guard lock(recognizer_mutex_);
      r = recognizer_.recognize(pcm);
    }
    host().info("sound: heard \"" + r.text + "\" (" + source + ")");
    if (r.text.empty()) return;
    if (const std::string why = echo_.echo(r.text, now()); !why.empty()) {
      host().info("sound: dropped \"" + r.text + "\" as the robot's own voice: " + why);
      std::lock_guard lock(pending_mutex_);
      ++echoes_;
      return;
    }
    add({r.text, r.confidence, source, Meaning{r.command, r.context}, now()});
  }

  void add(Heard heard) {
    std::lock_guard lock(pending_mutex_);
    if (pending_.size() >= kMaxPending) {
      host().warn("sound: dropped \"" + heard.text + "\": " + std::to_string(kMaxPending) + " utterances wait for a frame");
      return;
    }
    pending_.push_back(std::move(heard));
  }

  // One patch for everything heard since the last frame.
  void flush() {
    std::vector<Heard> heard;
    {
      std::lock_guard lock(pending_mutex_);
      heard.swap(pending_);
    }
    const std::size_t echoes_now = echoes();
    if (heard.empty() && echoes_now == echoes_reported_) return;
    echoes_reported_ = echoes_now;
    nlohmann::json patch = {{"events", nlohmann::json::array()}};
    nlohmann::json last;
    for (const Heard& h : heard) {
      nlohmann::json event = {{"text", h.text}, {"confidence", h.confidence}, {"channel", h.channel}};
      nlohmann::json mapping = nullptr;
      if (h.meaning.context) {
        const Context& c = *h.meaning.context;
        event["type"] = "context_statement";
        event["object"] = c.object;
        event["location"] = c.location;
        patch["objects"][c.object]["location"] = c.location;
        mapping = {{"object", c.object}, {"location", c.location}};
      } else {
        event["type"] = "utterance";
        if (h.meaning.command) {
          event["skill"] = h.meaning.command->skill;
          event["item"] = h.meaning.command->object;
          mapping = {{"skill", h.meaning.command->skill}, {"item", h.meaning.command->object}};
        }
      }
      patch["events"].push_back(event);
      last = {{"t", h.t}, {"text", h.text}, {"confidence", h.confidence}, {"channel", h.channel}, {"mapping", mapping}};
    }
    total_ += heard.size();
    patch["extensions"]["sound"]["echoes_dropped"] = echoes_now;  // the robot's own voice, not an utterance
    if (!heard.empty()) {
      patch["extensions"]["sound"]["heard"] = total_;
      patch["extensions"]["sound"]["last"] = last;
    } else {
      patch.erase("events");
    }
    if (host().emit_evidence(patch.dump()) != AURA_OK) host().warn("sound: the host refused the evidence");
  }

  double now() const { return static_cast<double>(host().now_ns()) / 1e9; }

  std::size_t echoes() {
    std::lock_guard lock(pending_mutex_);
    return echoes_;
  }

  static EchoConfig echo_config(std::string_view config_json) {
    const nlohmann::json config = support::parse_object_or_throw(config_json, kName, "config");
    EchoConfig echo;
    if (const auto it = config.find("echo"); it != config.end()) {
      echo.suppress = it->value("suppress", echo.suppress);
      echo.tail_s = it->value("tail_s", echo.tail_s);
      echo.window_s = it->value("window_s", echo.window_s);
    }
    return echo;
  }

  void open_alsa(const nlohmann::json& alsa) {
#ifdef AURA_SOUND_ALSA
    AlsaInput input;
    input.device = alsa.value("device", input.device);
    if (alsa.contains("config_file")) {
      std::filesystem::path file = alsa["config_file"].get<std::string>();
      if (file.is_relative()) file = std::filesystem::path(support::run_task_dir(run_, task_.dir.string())) / file;
      input.config_file = file;
    }
    input.endpoint.threshold_dbfs = alsa.value("threshold_dbfs", input.endpoint.threshold_dbfs);
    input.endpoint.min_speech_s = alsa.value("min_speech_s", input.endpoint.min_speech_s);
    input.endpoint.trailing_silence_s = alsa.value("trailing_silence_s", input.endpoint.trailing_silence_s);
    input.endpoint.max_utterance_s = alsa.value("max_utterance_s", input.endpoint.max_utterance_s);
    try {
      capture_ = std::make_unique<AlsaCapture>(
          input, [this](std::vector<std::int16_t> pcm) { hear(pcm, "microphone"); },
          [this](const std::string& message) { host().error("sound: " + message); });
    } catch (const SoundError& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("sound: config /input/alsa: ") + e.what());
    }
#else
    (void)alsa;
    throw sdk::Error(AURA_INVALID_ARGUMENT,
                     "sound: config /input/alsa: this build has no ALSA (install libasound2-dev and rebuild)");
#endif
  }

  task::Task task_;
  Recognizer recognizer_;
  std::mutex recognizer_mutex_;
  std::optional<AudioLlmRecognizer> audio_llm_;  // set: "recognizer": {"audio_llm": ...}
  nlohmann::json run_;
  std::filesystem::path dir_;
  std::mutex pending_mutex_;
  std::vector<Heard> pending_;
  std::size_t total_ = 0;
  std::size_t echoes_ = 0;  // under pending_mutex_
  std::size_t echoes_reported_ = 0;
  EchoFilter echo_;
#ifdef AURA_SOUND_ALSA
  std::unique_ptr<AlsaCapture> capture_;  // last: its thread stops before the rest goes
#endif
};

}  // namespace aura::sound

AURA_PLUGIN(aura::sound::SoundPlugin)
