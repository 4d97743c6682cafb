// auraplug/sound/alsa_capture.hpp -- microphone input through ALSA: a capture thread reads
// 16 kHz mono S16 frames from a PCM device, cuts them into utterances (auraplug/sound/endpoint.hpp)
// and hands each one to a callback, on the capture thread.
//
// The device is a PCM name ("default", "hw:1,0", "plughw:1"), looked up in the system's
// ALSA configuration, or in `config_file` when given: an ALSA configuration file that
// defines it (snd_pcm_open_lconf), e.g. a `type file` PCM whose `infile` is raw audio.
// Opening fails at construction with SoundError naming the device and ALSA's reason.
// A read error the driver cannot recover from ends the thread and is reported once
// through `on_error`. THREAD: construct, start and stop from one thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "auraplug/sound/endpoint.hpp"

namespace aura::sound {

struct AlsaInput {
  std::string device = "default";
  std::optional<std::filesystem::path> config_file;
  EndpointConfig endpoint;
};

class AlsaCapture {
 public:
  using OnUtterance = std::function<void(std::vector<std::int16_t> pcm_16k)>;
  using OnError = std::function<void(const std::string& message)>;

  AlsaCapture(const AlsaInput& input, OnUtterance on_utterance, OnError on_error);
  ~AlsaCapture();
  AlsaCapture(const AlsaCapture&) = delete;
  AlsaCapture& operator=(const AlsaCapture&) = delete;

  void start();
  void stop();  // joins the thread; the utterance in progress is dropped

 private:
  void run();

  struct Handle;
  std::unique_ptr<Handle> handle_;
  AlsaInput input_;
  OnUtterance on_utterance_;
  OnError on_error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace aura::sound
