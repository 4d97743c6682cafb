#include "auraplug/sound/audio_llm.hpp"

#include <algorithm>
#include <cctype>
#include <exception>

#include "aura/model/chat_request.hpp"

namespace aura::sound {
namespace {

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<std::uint8_t>((v >> shift) & 0xFF));
}
void put_tag(std::vector<std::uint8_t>& out, const char* tag) { out.insert(out.end(), tag, tag + 4); }

std::string trim(std::string text) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  text.erase(text.begin(), std::find_if(text.begin(), text.end(), not_space));
  text.erase(std::find_if(text.rbegin(), text.rend(), not_space).base(), text.end());
  return text;
}

}  // namespace

std::optional<AudioLlmConfig> parse_recognizer(const nlohmann::json& config) {
  if (!config.is_object() || !config.contains("recognizer")) return std::nullopt;
  const nlohmann::json& value = config["recognizer"];
  if (value == "pocketsphinx") return std::nullopt;
  if (!value.is_object() || value.size() != 1 || !value.contains("audio_llm") || !value["audio_llm"].is_object())
    throw SoundError("config /recognizer: found " + value.dump() +
                     ", expected \"pocketsphinx\" or {\"audio_llm\": {\"endpoint\": ..., \"prompt\": ...}}");
  const nlohmann::json& llm = value["audio_llm"];
  AudioLlmConfig out;
  for (const auto& [key, item] : llm.items()) {
    if (key != "endpoint" && key != "prompt")
      throw SoundError("config /recognizer/audio_llm/" + key + ": unknown field, expected endpoint or prompt");
    if (!item.is_string() || item.get<std::string>().empty())
      throw SoundError("config /recognizer/audio_llm/" + key + ": found " + item.dump() + ", expected a non-empty string");
  }
  if (!llm.contains("endpoint"))
    throw SoundError("config /recognizer/audio_llm/endpoint: missing, expected the name of an entry of model_endpoints");
  out.endpoint = llm["endpoint"].get<std::string>();
  if (llm.contains("prompt")) out.prompt = llm["prompt"].get<std::string>();
  return out;
}

std::vector<std::uint8_t> encode_wav_16k(const std::vector<std::int16_t>& pcm) {
  const auto data_bytes = static_cast<std::uint32_t>(pcm.size() * 2);
  std::vector<std::uint8_t> out;
  out.reserve(44 + data_bytes);
  put_tag(out, "RIFF");
  put32(out, 36 + data_bytes);
  put_tag(out, "WAVE");
  put_tag(out, "fmt ");
  put32(out, 16);
  put16(out, 1);          // PCM
  put16(out, 1);          // mono
  put32(out, 16000);      // sample rate
  put32(out, 16000 * 2);  // byte rate
  put16(out, 2);          // block align
  put16(out, 16);         // bits per sample
  put_tag(out, "data");
  put32(out, data_bytes);
  for (const std::int16_t sample : pcm) put16(out, static_cast<std::uint16_t>(sample));
  return out;
}

nlohmann::json audio_llm_request(const AudioLlmConfig& config, const std::vector<std::int16_t>& pcm) {
  nlohmann::json body = model::ChatRequest().system(config.prompt).audio(encode_wav_16k(pcm), "wav").stream().body();
  body["x-aura-endpoint"] = config.endpoint;
  return body;
}

AudioLlmRecognizer::AudioLlmRecognizer(AudioLlmConfig config, const Grammar& grammar, Chat chat)
    : config_(std::move(config)), grammar_(grammar), chat_(std::move(chat)) {}

Recognition AudioLlmRecognizer::recognize(const std::vector<std::int16_t>& pcm) const {
  const std::string where = "audio_llm recognizer, model endpoint \"" + config_.endpoint + "\": ";
  std::string answer;
  try {
    answer = chat_(audio_llm_request(config_, pcm).dump());
  } catch (const std::exception& e) {
    throw SoundError(where + e.what() + " (the host's log has the model service's reason)");
  }
  const nlohmann::json body = nlohmann::json::parse(answer, nullptr, false);
  const nlohmann::json* content = nullptr;
  if (body.is_object() && body.contains("choices") && body["choices"].is_array() && !body["choices"].empty() &&
      body["choices"][0].is_object() && body["choices"][0].contains("message") && body["choices"][0]["message"].is_object() &&
      body["choices"][0]["message"].contains("content"))
    content = &body["choices"][0]["message"]["content"];
  if (!content || !content->is_string())
    throw SoundError(where + "the answer has no /choices/0/message/content string");
  Recognition r;
  r.text = trim(content->get<std::string>());
  if (r.text.empty()) return r;
  r.confidence = 1.0;
  const Meaning meaning = interpret(grammar_, r.text);
  r.command = meaning.command;
  r.context = meaning.context;
  return r;
}

}  // namespace aura::sound
