// robot_voice.hpp (private to aura_runtime) -- the run's voice: workflow_config.voice to an
// aura::voice::Voice (docs/voice.md).
//
// say() queues the text on the voice's worker (never blocks the cycle) when a voice is
// configured; what the worker spoke comes back through take_spoken() on the cycle thread,
// where the runtime writes it into the world model, tells the monitors (echo suppression)
// and hands the audio to the recorder. Without "voice" in the profile (or "output":
// "none") nothing is synthesised. THREAD: say() / take_spoken() on the cycle thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "aura/task/task.hpp"

#ifdef AURA_HAS_VOICE
#include "aura/voice/voice.hpp"
#endif

namespace aura::runtime {

struct SpokenLine {
  std::string text, kind;
  double t = 0.0;  // the decision's time
  double duration_s = 0.0;
  std::optional<std::filesystem::path> wav;
  std::string error;
  // The audio as a WAV file's bytes (mono S16), for the recorder and GET /api/speech; null
  // when not spoken.
  std::shared_ptr<const std::string> wav_data;
};

class RobotVoice {
 public:
  // Throws std::runtime_error naming workflow_config/voice when the voice, device or output
  // does not work (or the build has no espeak-ng). `wav_always`: write WAVs even when the
  // output is "alsa" (a recording wants the audio).
  RobotVoice(const task::Task& task, const std::optional<std::filesystem::path>& out_dir, bool wav_always);
  ~RobotVoice();
  bool enabled() const;
  bool audible() const { return audible_; }  // played on a device (output "alsa"): it can echo
  void say(const std::string& text, const std::string& kind, double t);
  std::vector<SpokenLine> take_spoken();
  void drain();  // the end of the run: waits for what is queued

 private:
  bool audible_ = false;
  std::mutex mutex_;
  std::vector<SpokenLine> spoken_;
#ifdef AURA_HAS_VOICE
  std::unique_ptr<voice::Voice> voice_;
#endif
};

}  // namespace aura::runtime
