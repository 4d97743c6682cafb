// The voice's worker thread (aura/voice/voice.hpp).
#include <cstdio>
#include <exception>

#include <spdlog/spdlog.h>

#include "aura/voice/voice.hpp"

namespace aura::voice {

Voice::Voice(Options options, OnSpoken on_spoken) : options_(std::move(options)), on_spoken_(std::move(on_spoken)) {
  if (options_.settings.rate_wpm < 80 || options_.settings.rate_wpm > 450)
    throw VoiceError("rate " + std::to_string(options_.settings.rate_wpm) + " words per minute, expected 80..450");
  check_voice(options_.settings.voice);
  if (options_.play) play_alsa(options_.device, options_.alsa_config, Pcm{});  // opens it once: a bad device fails now
  if (options_.wav_dir) {
    std::error_code ec;
    std::filesystem::create_directories(*options_.wav_dir, ec);
    if (ec) throw VoiceError("cannot create " + options_.wav_dir->string() + ": " + ec.message());
  }
  worker_ = std::thread([this] { run(); });
}

Voice::~Voice() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

bool Voice::say(std::string text, std::string kind, double t) {
  if (text.empty()) return false;
  {
    std::lock_guard lock(mutex_);
    if (queue_.size() >= options_.max_queue) {
      spdlog::warn("voice: dropped \"{}\": {} utterances wait to be spoken", text, queue_.size());
      return false;
    }
    queue_.push_back({std::move(text), std::move(kind), t});
  }
  wake_.notify_one();
  return true;
}

void Voice::drain() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return (queue_.empty() && !busy_) || stop_; });
}

void Voice::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_) break;
    const Item item = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    const Spoken spoken = speak(item);
    try {
      if (on_spoken_) on_spoken_(spoken);
    } catch (const std::exception& e) {
      spdlog::error("voice: reporting \"{}\" failed: {}", item.text, e.what());
    }
    lock.lock();
    busy_ = false;
    idle_.notify_all();
  }
  busy_ = false;
  idle_.notify_all();
}

Spoken Voice::speak(const Item& item) {
  Spoken out{item.text, item.kind, item.t, 0.0, std::nullopt, std::nullopt, ""};
  try {
    Pcm pcm = synthesize(item.text, options_.settings);
    out.duration_s = pcm.duration_s();
    if (options_.wav_dir) {
      char name[64];
      std::snprintf(name, sizeof name, "robot_%04llu_t%09.3f.wav", static_cast<unsigned long long>(++count_), item.t);
      out.wav = *options_.wav_dir / name;
      write_wav(*out.wav, pcm);
    }
    if (options_.play) play_alsa(options_.device, options_.alsa_config, pcm);
    spdlog::info("voice: said \"{}\" ({:.2f} s{}{})", item.text, out.duration_s, out.wav ? ", " : "",
                 out.wav ? out.wav->filename().string() : std::string());
    out.pcm = std::move(pcm);
  } catch (const VoiceError& e) {
    out.error = e.what();
    spdlog::error("voice: \"{}\" not spoken: {}", item.text, e.what());
  }
  return out;
}

}  // namespace aura::voice
