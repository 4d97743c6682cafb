#include "auraplug/sound/speech.hpp"

#include <pocketsphinx.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

namespace aura::sound {
namespace {

constexpr const char* kModelDir = AURA_SPHINX_MODEL_DIR;

std::uint32_t le32(const std::vector<char>& b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24;
}
std::uint16_t le16(const std::vector<char>& b, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1]) << 8);
}

}  // namespace

std::vector<std::int16_t> read_wav_16k(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SoundError(file.string() + ": cannot open");
  return decode_wav_16k(std::vector<char>((std::istreambuf_iterator<char>(in)), {}), file.string());
}

std::vector<std::int16_t> decode_wav_16k(const std::vector<char>& b, const std::string& name) {
  const std::filesystem::path file = name;
  if (b.size() < 12 || std::memcmp(b.data(), "RIFF", 4) != 0 || std::memcmp(b.data() + 8, "WAVE", 4) != 0)
    throw SoundError(file.string() + ": found no RIFF/WAVE header, expected a WAV file");
  std::uint16_t format = 0, channels = 0, bits = 0;
  std::uint32_t rate = 0;
  const char* samples = nullptr;
  std::size_t bytes = 0;
  for (std::size_t at = 12; at + 8 <= b.size();) {
    const std::uint32_t size = le32(b, at + 4);
    const std::size_t body = at + 8;
    if (body + size > b.size() && std::memcmp(b.data() + at, "data", 4) != 0)
      throw SoundError(file.string() + ": chunk at byte " + std::to_string(at) + " runs past the end");
    if (std::memcmp(b.data() + at, "fmt ", 4) == 0 && size >= 16 && body + 16 <= b.size()) {
      format = le16(b, body);
      channels = le16(b, body + 2);
      rate = le32(b, body + 4);
      bits = le16(b, body + 14);
    } else if (std::memcmp(b.data() + at, "data", 4) == 0) {
      samples = b.data() + body;
      bytes = std::min<std::size_t>(size, b.size() - body);  // a streamed WAV may say 0xffffffff
      break;
    }
    at = body + size + (size & 1);
  }
  if (format != 1 || bits != 16 || channels < 1 || channels > 2 || rate < 8000 || rate > 192000)
    throw SoundError(file.string() + ": found format " + std::to_string(format) + ", " + std::to_string(bits) + " bit, " +
                     std::to_string(channels) + " channels at " + std::to_string(rate) + " Hz, expected 16-bit PCM mono or stereo");
  if (!samples) throw SoundError(file.string() + ": found no data chunk");
  const std::size_t frames = bytes / (2u * channels);
  std::vector<double> mono(frames);
  for (std::size_t i = 0; i < frames; ++i) {
    double sum = 0;
    for (std::size_t c = 0; c < channels; ++c) {
      std::int16_t v;
      std::memcpy(&v, samples + 2 * (i * channels + c), 2);
      sum += v;
    }
    mono[i] = sum / channels;
  }
  std::vector<std::int16_t> out;
  if (frames < 2) return out;
  const double step = static_cast<double>(rate) / 16000.0;
  for (double p = 0; p < static_cast<double>(frames - 1); p += step) {
    const auto i = static_cast<std::size_t>(p);
    const double f = p - static_cast<double>(i);
    out.push_back(static_cast<std::int16_t>(std::lround(mono[i] * (1 - f) + mono[i + 1] * f)));
  }
  return out;
}

struct Recognizer::Impl {
  cmd_ln_t* config = nullptr;
  ps_decoder_t* decoder = nullptr;
  ~Impl() {
    if (decoder) ps_free(decoder);
    if (config) cmd_ln_free_r(config);
  }
};

Recognizer::Recognizer(const task::Task& task) : impl_(std::make_unique<Impl>()) {
  const std::string dict = std::string(kModelDir) + "/cmudict-en-us.dict";
  std::vector<std::string> words;
  {
    std::ifstream in(dict);
    if (!in) throw SoundError("sound: " + dict + ": cannot open the PocketSphinx dictionary (install pocketsphinx-en-us)");
    for (std::string line; std::getline(in, line);) {
      const auto space = line.find(' ');
      if (space != std::string::npos && line.find('(') > space) words.push_back(line.substr(0, space));
    }
  }
  grammar_ = make_grammar(task, words);
  const std::string hmm = std::string(kModelDir) + "/en-us";
  impl_->config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-dict", dict.c_str(), "-logfn", "/dev/null",
                              nullptr);
  if (!impl_->config) throw SoundError("sound: PocketSphinx rejected its configuration (model " + hmm + ")");
  impl_->decoder = ps_init(impl_->config);
  if (!impl_->decoder) throw SoundError("sound: PocketSphinx could not load the model " + hmm);
  if (ps_set_jsgf_string(impl_->decoder, "aura", grammar_.jsgf.c_str()) < 0 || ps_set_search(impl_->decoder, "aura") < 0)
    throw SoundError("sound: PocketSphinx refused the generated grammar:\n" + grammar_.jsgf);
}

Recognizer::~Recognizer() = default;

Recognition Recognizer::recognize(const std::vector<std::int16_t>& pcm) {
  ps_decoder_t* ps = impl_->decoder;
  if (ps_start_utt(ps) < 0) throw SoundError("sound: PocketSphinx could not start an utterance");
  ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE);
  ps_end_utt(ps);
  std::int32_t score = 0;
  const char* hyp = ps_get_hyp(ps, &score);
  Recognition r;
  if (!hyp || !*hyp) return r;
  r.text = hyp;
  r.confidence = std::clamp(logmath_exp(ps_get_logmath(ps), ps_get_prob(ps)), 0.0, 1.0);
  Meaning meaning = interpret(grammar_, r.text);
  r.command = std::move(meaning.command);
  r.context = std::move(meaning.context);
  return r;
}

}  // namespace aura::sound
