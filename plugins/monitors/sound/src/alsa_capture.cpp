#include "auraplug/sound/alsa_capture.hpp"

#include <alsa/asoundlib.h>

#include <exception>
#include <memory>

#include "auraplug/sound/speech.hpp"

namespace aura::sound {

struct AlsaCapture::Handle {
  snd_config_t* config = nullptr;
  snd_pcm_t* pcm = nullptr;
  ~Handle() {
    if (pcm) snd_pcm_close(pcm);
    if (config) snd_config_delete(config);
  }
};

namespace {

std::string device_error(const AlsaInput& input, const std::string& what) {
  return "ALSA device \"" + input.device + "\"" +
         (input.config_file ? " (from " + input.config_file->string() + ")" : std::string()) + " not available: " + what;
}

snd_config_t* load_config(const AlsaInput& input) {
  snd_input_t* in = nullptr;
  int e = snd_input_stdio_open(&in, input.config_file->c_str(), "r");
  if (e < 0) throw SoundError(device_error(input, "cannot open the configuration file: " + std::string(snd_strerror(e))));
  snd_config_t* top = nullptr;
  e = snd_config_top(&top);
  if (e >= 0) e = snd_config_load(top, in);
  snd_input_close(in);
  if (e < 0) {
    if (top) snd_config_delete(top);
    throw SoundError(device_error(input, "the configuration file does not parse: " + std::string(snd_strerror(e))));
  }
  return top;
}

}  // namespace

AlsaCapture::AlsaCapture(const AlsaInput& input, OnUtterance on_utterance, OnError on_error)
    : handle_(std::make_unique<Handle>()), input_(input), on_utterance_(std::move(on_utterance)), on_error_(std::move(on_error)) {
  if (input.config_file) handle_->config = load_config(input);
  const int e = handle_->config
                    ? snd_pcm_open_lconf(&handle_->pcm, input.device.c_str(), SND_PCM_STREAM_CAPTURE, 0, handle_->config)
                    : snd_pcm_open(&handle_->pcm, input.device.c_str(), SND_PCM_STREAM_CAPTURE, 0);
  if (e < 0) {
    handle_->pcm = nullptr;
    throw SoundError(device_error(input, snd_strerror(e)));
  }
  // 16 kHz mono S16, resampled by ALSA when the device needs it; 100 ms of latency.
  const int p = snd_pcm_set_params(handle_->pcm, SND_PCM_FORMAT_S16, SND_PCM_ACCESS_RW_INTERLEAVED, 1, 16000, 1, 100000);
  if (p < 0) throw SoundError(device_error(input, std::string("refuses 16 kHz mono S16 capture: ") + snd_strerror(p)));
}

AlsaCapture::~AlsaCapture() { stop(); }

void AlsaCapture::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void AlsaCapture::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void AlsaCapture::run() {
  Endpointer endpointer(input_.endpoint);
  std::vector<std::int16_t> buffer(Endpointer::kFrame);
  while (!stop_.load()) {
    snd_pcm_sframes_t n = snd_pcm_readi(handle_->pcm, buffer.data(), buffer.size());
    if (n < 0) {
      const int recovered = snd_pcm_recover(handle_->pcm, static_cast<int>(n), 1);
      if (recovered < 0) {
        on_error_(device_error(input_, std::string("capture failed: ") + snd_strerror(recovered)));
        return;
      }
      continue;
    }
    try {
      for (auto& utterance : endpointer.push(buffer.data(), static_cast<std::size_t>(n))) on_utterance_(std::move(utterance));
    } catch (const std::exception& e) {
      on_error_(std::string("an utterance from the microphone was lost: ") + e.what());
    }
  }
}

}  // namespace aura::sound
