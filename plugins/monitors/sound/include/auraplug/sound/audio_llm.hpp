// auraplug/sound/audio_llm.hpp -- the sound monitor's "audio_llm" recognizer: speech goes to an
// audio language model through the host's model service (host->model_chat), streamed.
//
// Config: "recognizer": "pocketsphinx" (the default) or
//   "recognizer": {"audio_llm": {"endpoint": "<name in the task's model_endpoints>",
//                                "prompt": "<system prompt>"}}   (prompt optional)
// The utterance, already decoded and resampled to 16 kHz mono, is re-encoded as a 16-bit
// PCM WAV and sent as {"type": "input_audio", "input_audio": {"data": <base64>, "format":
// "wav"}} in a user message after the system prompt, with "stream": true and
// "x-aura-endpoint". The answer's content is the transcript; it is interpreted by
// interpret() (auraplug/sound/interpret.hpp) exactly as PocketSphinx's text is. The model
// reports no confidence: a transcript gets confidence 1.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/sound/speech.hpp"

namespace aura::sound {

struct AudioLlmConfig {
  std::string endpoint;
  std::string prompt =
      "You transcribe one spoken command to a robot assistant. Answer with the exact words spoken, "
      "in lower case, and nothing else.";
};

// The "recognizer" value of the plugin config (absent = pocketsphinx): std::nullopt for
// PocketSphinx, the audio_llm settings otherwise. Throws SoundError naming the field
// ("config /recognizer/audio_llm/endpoint: ...").
std::optional<AudioLlmConfig> parse_recognizer(const nlohmann::json& config);

// A 16-bit PCM mono WAV file at 16 kHz holding `pcm`.
std::vector<std::uint8_t> encode_wav_16k(const std::vector<std::int16_t>& pcm);

// The request body sent for one utterance (see above).
nlohmann::json audio_llm_request(const AudioLlmConfig& config, const std::vector<std::int16_t>& pcm);

class AudioLlmRecognizer {
 public:
  // `chat` sends a request body and returns the response body text (sdk::Host::model_chat);
  // it may throw. `grammar` (the task's) maps the transcript; it must outlive this object.
  using Chat = std::function<std::string(const std::string& request_json)>;
  AudioLlmRecognizer(AudioLlmConfig config, const Grammar& grammar, Chat chat);

  // Throws SoundError naming the endpoint when the call fails or the answer has no content.
  Recognition recognize(const std::vector<std::int16_t>& pcm_16k) const;
  const AudioLlmConfig& config() const { return config_; }

 private:
  AudioLlmConfig config_;
  const Grammar& grammar_;
  Chat chat_;
};

}  // namespace aura::sound
