// aura/voice/voice.hpp -- the robot's voice: text to speech with the espeak-ng library, to
// an ALSA playback device and/or a WAV file (docs/voice.md).
//
// synthesize() turns text into 16-bit mono PCM at espeak-ng's rate (22050 Hz). espeak-ng
// keeps process-wide state, so every call takes one process-wide lock. Voice owns a worker
// thread: say() only queues the text (it never blocks the caller, the control loop), and the
// worker synthesises, writes the WAV when asked and plays it, then reports what it did
// through `on_spoken` (on the worker thread). A full queue drops the new text with a
// warning. THREAD: say() and drain() from any thread; on_spoken runs on the worker.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace aura::voice {

class VoiceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Pcm {
  int sample_rate = 22050;
  std::vector<std::int16_t> samples;  // mono
  double duration_s() const { return sample_rate > 0 ? static_cast<double>(samples.size()) / sample_rate : 0.0; }
};

struct Settings {
  std::string voice = "en-us";  // an espeak-ng voice name (`espeak-ng --voices`)
  int rate_wpm = 160;           // words per minute, 80..450
};

// Throws VoiceError when espeak-ng cannot start, the voice is unknown or synthesis fails.
Pcm synthesize(const std::string& text, const Settings& settings);
// Throws VoiceError when `voice` is not an espeak-ng voice (the message lists how to see them).
void check_voice(const std::string& voice);

// The bytes of a 16-bit PCM mono RIFF/WAVE file of `pcm`.
std::string wav_bytes(const Pcm& pcm);
// wav_bytes() into `file`; throws VoiceError naming the file.
void write_wav(const std::filesystem::path& file, const Pcm& pcm);

// Plays `pcm` on the ALSA PCM `device` (blocking until drained). `config_file`: an ALSA
// configuration to read the device from instead of the system's. Throws VoiceError naming
// the device. Without ALSA in the build, throws saying so.
void play_alsa(const std::string& device, const std::optional<std::filesystem::path>& config_file, const Pcm& pcm);
bool has_alsa();

struct Options {
  Settings settings;
  bool play = false;                                // to ALSA
  std::string device = "default";
  std::optional<std::filesystem::path> alsa_config;  // see play_alsa
  std::optional<std::filesystem::path> wav_dir;     // write each utterance here
  std::size_t max_queue = 16;
};

// What the worker did with one utterance.
struct Spoken {
  std::string text;
  std::string kind;        // "speech" (SPEAK) or "question" (ASK_HUMAN)
  double t = 0.0;          // the run time the decision was made at
  double duration_s = 0.0;
  std::optional<std::filesystem::path> wav;  // written, when wav_dir is set
  std::optional<Pcm> pcm;                    // the audio (for the recorder)
  std::string error;       // "" = spoken; else what failed (synthesis, file, device)
};

class Voice {
 public:
  using OnSpoken = std::function<void(const Spoken&)>;
  // Checks the voice and, with play, that the device opens; throws VoiceError otherwise.
  Voice(Options options, OnSpoken on_spoken);
  ~Voice();  // finishes the utterance in progress, drops the rest
  Voice(const Voice&) = delete;
  Voice& operator=(const Voice&) = delete;

  // Queues the text; false (and nothing queued) when the queue is full or text is empty.
  bool say(std::string text, std::string kind, double t);
  // Waits until every queued utterance was spoken (the end of a run).
  void drain();
  const Options& options() const { return options_; }

 private:
  struct Item {
    std::string text, kind;
    double t;
  };
  void run();
  Spoken speak(const Item& item);

  Options options_;
  OnSpoken on_spoken_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Item> queue_;
  bool busy_ = false;
  bool stop_ = false;
  std::uint64_t count_ = 0;
  std::thread worker_;
};

}  // namespace aura::voice
