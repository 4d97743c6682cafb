// ALSA playback (aura/voice/voice.hpp); without ALSA in the build, play_alsa() refuses.
#include "aura/voice/voice.hpp"

#ifdef AURA_VOICE_ALSA
#include <alsa/asoundlib.h>
#endif

namespace aura::voice {

#ifdef AURA_VOICE_ALSA
namespace {

std::string device_error(const std::string& device, const std::optional<std::filesystem::path>& file,
                         const std::string& what) {
  return "ALSA playback device \"" + device + "\"" + (file ? " (from " + file->string() + ")" : std::string()) + ": " + what;
}

struct Playback {
  snd_config_t* config = nullptr;
  snd_pcm_t* pcm = nullptr;
  ~Playback() {
    if (pcm) snd_pcm_close(pcm);
    if (config) snd_config_delete(config);
  }
};

void load_config(Playback& p, const std::string& device, const std::filesystem::path& file) {
  snd_input_t* in = nullptr;
  int e = snd_input_stdio_open(&in, file.c_str(), "r");
  if (e < 0) throw VoiceError(device_error(device, file, std::string("cannot open the configuration: ") + snd_strerror(e)));
  e = snd_config_top(&p.config);
  if (e >= 0) e = snd_config_load(p.config, in);
  snd_input_close(in);
  if (e < 0) throw VoiceError(device_error(device, file, std::string("the configuration does not parse: ") + snd_strerror(e)));
}

}  // namespace

bool has_alsa() { return true; }

void play_alsa(const std::string& device, const std::optional<std::filesystem::path>& config_file, const Pcm& pcm) {
  Playback p;
  if (config_file) load_config(p, device, *config_file);
  int e = p.config ? snd_pcm_open_lconf(&p.pcm, device.c_str(), SND_PCM_STREAM_PLAYBACK, 0, p.config)
                   : snd_pcm_open(&p.pcm, device.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
  if (e < 0) {
    p.pcm = nullptr;
    throw VoiceError(device_error(device, config_file, std::string("cannot open: ") + snd_strerror(e)));
  }
  e = snd_pcm_set_params(p.pcm, SND_PCM_FORMAT_S16, SND_PCM_ACCESS_RW_INTERLEAVED, 1,
                         static_cast<unsigned>(pcm.sample_rate), 1, 100000);
  if (e < 0) throw VoiceError(device_error(device, config_file, std::string("refuses mono S16: ") + snd_strerror(e)));
  std::size_t done = 0;
  while (done < pcm.samples.size()) {
    const snd_pcm_sframes_t n = snd_pcm_writei(p.pcm, pcm.samples.data() + done, pcm.samples.size() - done);
    if (n < 0) {
      if (snd_pcm_recover(p.pcm, static_cast<int>(n), 1) < 0)
        throw VoiceError(device_error(device, config_file, std::string("write failed: ") + snd_strerror(static_cast<int>(n))));
      continue;
    }
    done += static_cast<std::size_t>(n);
  }
  snd_pcm_drain(p.pcm);
}
#else
bool has_alsa() { return false; }

void play_alsa(const std::string& device, const std::optional<std::filesystem::path>&, const Pcm&) {
  throw VoiceError("ALSA playback device \"" + device + "\": this build has no ALSA (install libasound2-dev and rebuild)");
}
#endif

}  // namespace aura::voice
