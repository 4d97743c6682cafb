// espeak-ng synthesis and the WAV writer (aura/voice/voice.hpp).
#include <espeak-ng/speak_lib.h>

#include <cstring>
#include <fstream>
#include <mutex>

#include "aura/voice/voice.hpp"

namespace aura::voice {
namespace {

std::mutex& espeak_mutex() {
  static std::mutex m;
  return m;
}

std::vector<std::int16_t>* g_sink = nullptr;  // the call in progress (under espeak_mutex)
int g_rate = 0;                               // espeak-ng's sample rate once initialised

int collect(short* wav, int count, espeak_EVENT*) {
  if (wav && count > 0 && g_sink) g_sink->insert(g_sink->end(), wav, wav + count);
  return 0;  // go on
}

// Under espeak_mutex.
void initialise() {
  if (g_rate > 0) return;
  // DONT_EXIT: espeak-ng must not end the process when its data is missing.
  const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_DONT_EXIT);
  if (rate <= 0) throw VoiceError("espeak-ng did not start (is espeak-ng-data installed?)");
  espeak_SetSynthCallback(collect);
  g_rate = rate;
}

void set_voice(const std::string& voice) {
  if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
    throw VoiceError("\"" + voice + "\" is not an espeak-ng voice (`espeak-ng --voices` lists them, e.g. en-us, en, en-us+f3)");
}

}  // namespace

void check_voice(const std::string& voice) {
  std::lock_guard lock(espeak_mutex());
  initialise();
  set_voice(voice);
}

Pcm synthesize(const std::string& text, const Settings& settings) {
  std::lock_guard lock(espeak_mutex());
  initialise();
  set_voice(settings.voice);
  if (espeak_SetParameter(espeakRATE, settings.rate_wpm, 0) != EE_OK)
    throw VoiceError("espeak-ng refused the rate " + std::to_string(settings.rate_wpm) + " words per minute");
  Pcm pcm;
  pcm.sample_rate = g_rate;
  g_sink = &pcm.samples;
  const espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, nullptr, nullptr);
  if (e == EE_OK) espeak_Synchronize();
  g_sink = nullptr;
  if (e != EE_OK) throw VoiceError("espeak-ng could not synthesise \"" + text + "\" (error " + std::to_string(e) + ")");
  return pcm;
}

std::string wav_bytes(const Pcm& pcm) {
  std::string out;
  const auto put32 = [&out](std::uint32_t v) {
    for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<char>(v >> shift));
  };
  const auto put16 = [&out](std::uint16_t v) {
    out.push_back(static_cast<char>(v));
    out.push_back(static_cast<char>(v >> 8));
  };
  const auto data = static_cast<std::uint32_t>(pcm.samples.size() * 2);
  out.reserve(44 + data);
  out.append("RIFF");
  put32(36 + data);
  out.append("WAVEfmt ");
  put32(16);
  put16(1);  // PCM
  put16(1);  // mono
  put32(static_cast<std::uint32_t>(pcm.sample_rate));
  put32(static_cast<std::uint32_t>(pcm.sample_rate * 2));
  put16(2);
  put16(16);
  out.append("data");
  put32(data);
  for (const std::int16_t s : pcm.samples) put16(static_cast<std::uint16_t>(s));
  return out;
}

void write_wav(const std::filesystem::path& file, const Pcm& pcm) {
  const std::string bytes = wav_bytes(pcm);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw VoiceError("cannot write " + file.string() + ": " + std::strerror(errno));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw VoiceError("cannot write " + file.string() + ": " + std::strerror(errno));
}

}  // namespace aura::voice
