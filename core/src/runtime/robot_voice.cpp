#include "robot_voice.hpp"

#include <stdexcept>

#include <spdlog/spdlog.h>

namespace aura::runtime {

#ifdef AURA_HAS_VOICE
RobotVoice::RobotVoice(const task::Task& task, const std::optional<std::filesystem::path>& out_dir, bool wav_always) {
  const task::VoiceConfig& config = task.profile.workflow.voice;
  if (!config.enabled || config.output == "none") return;
  const std::string where = task.files.profile.string() + ": /workflow_config/voice: ";
  voice::Options options;
  options.settings.voice = config.voice;
  options.settings.rate_wpm = config.rate_wpm;
  options.play = config.output == "alsa";
  options.device = config.device;
  if (config.alsa_config) {
    std::filesystem::path file = *config.alsa_config;
    options.alsa_config = file.is_relative() ? task.dir / file : file;
  }
  if (config.output == "wav" || wav_always) {
    if (!out_dir) {
      if (config.output == "wav") throw std::runtime_error(where + "output \"wav\" writes under --out/speech; give --out");
    } else {
      options.wav_dir = *out_dir / "speech";
    }
  }
  try {
    voice_ = std::make_unique<voice::Voice>(std::move(options), [this](const voice::Spoken& s) {
      SpokenLine line{s.text, s.kind, s.t, s.duration_s, s.wav, s.error, nullptr};
      // Encoded here, on the voice's thread, not the cycle's.
      if (s.pcm) line.wav_data = std::make_shared<const std::string>(voice::wav_bytes(*s.pcm));
      std::lock_guard lock(mutex_);
      spoken_.push_back(std::move(line));
    });
  } catch (const voice::VoiceError& e) {
    throw std::runtime_error(where + e.what());
  }
  audible_ = config.output == "alsa";
  spdlog::info("voice: espeak-ng voice {} at {} wpm, output {}{}", config.voice, config.rate_wpm, config.output,
               config.output == "alsa" ? " (" + config.device + ")" : std::string());
}

RobotVoice::~RobotVoice() = default;

bool RobotVoice::enabled() const { return voice_ != nullptr; }

void RobotVoice::say(const std::string& text, const std::string& kind, double t) {
  if (voice_) voice_->say(text, kind, t);
}

void RobotVoice::drain() {
  if (voice_) voice_->drain();
}
#else
RobotVoice::RobotVoice(const task::Task& task, const std::optional<std::filesystem::path>&, bool) {
  const task::VoiceConfig& config = task.profile.workflow.voice;
  if (config.enabled && config.output != "none")
    throw std::runtime_error(task.files.profile.string() +
                             ": /workflow_config/voice: this build has no espeak-ng (install libespeak-ng-dev and rebuild)");
}
RobotVoice::~RobotVoice() = default;
bool RobotVoice::enabled() const { return false; }
void RobotVoice::say(const std::string&, const std::string&, double) {}
void RobotVoice::drain() {}
#endif

std::vector<SpokenLine> RobotVoice::take_spoken() {
  std::lock_guard lock(mutex_);
  std::vector<SpokenLine> out;
  out.swap(spoken_);
  return out;
}

}  // namespace aura::runtime
