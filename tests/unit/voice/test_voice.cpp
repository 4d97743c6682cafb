// aura_voice: espeak-ng synthesis through the library, its WAV file read back byte by byte,
// clear errors for an unknown voice, a bad rate and a missing device, ALSA playback into a
// test-local `type file` PCM (the bytes played land in a file), and the worker: say()
// returns at once and the utterance is reported spoken, with its WAV.
#include <catch2/catch.hpp>

#include <cmath>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>

#include "aura/voice/voice.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using aura::voice::Pcm;

namespace {

std::vector<char> bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t u32(const std::vector<char>& b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24;
}

double rms(const Pcm& pcm) {
  double sum = 0.0;
  for (auto s : pcm.samples) sum += static_cast<double>(s) * s;
  return pcm.samples.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(pcm.samples.size()));
}

}  // namespace

TEST_CASE("espeak-ng speaks through the library: audible PCM whose length follows the text and the rate") {
  const Pcm short_line = aura::voice::synthesize("yes", {"en-us", 160});
  const Pcm long_line = aura::voice::synthesize("Should I bring the resin or the hardener?", {"en-us", 160});
  const Pcm fast = aura::voice::synthesize("Should I bring the resin or the hardener?", {"en-us", 320});
  CHECK(long_line.sample_rate == 22050);
  CHECK(long_line.duration_s() > 1.0);
  CHECK(long_line.duration_s() < 6.0);
  CHECK(short_line.duration_s() < long_line.duration_s() / 2);
  CHECK(fast.duration_s() < long_line.duration_s() * 0.8);
  CHECK(rms(long_line) > 300.0);  // speech, not silence
}

TEST_CASE("the WAV file is 16-bit mono PCM holding exactly the samples") {
  aura::test::TempDir dir;
  const Pcm pcm = aura::voice::synthesize("the hardener", {"en-us", 160});
  aura::voice::write_wav(dir.path() / "x.wav", pcm);
  const auto b = bytes_of(dir.path() / "x.wav");
  REQUIRE(b.size() == 44 + pcm.samples.size() * 2);
  CHECK(std::string(b.data(), 4) == "RIFF");
  CHECK(std::string(b.data() + 8, 8) == "WAVEfmt ");
  CHECK(u32(b, 24) == 22050);
  CHECK(u32(b, 40) == pcm.samples.size() * 2);
  std::int16_t first = 0;
  std::memcpy(&first, b.data() + 44 + 2000, 2);
  CHECK(first == pcm.samples[1000]);
  CHECK_THROWS_WITH(aura::voice::write_wav(dir.path() / "no" / "x.wav", pcm), Catch::Contains("cannot write"));
}

TEST_CASE("an unknown voice and a bad rate are refused, naming what was expected") {
  CHECK_THROWS_WITH(aura::voice::check_voice("no-such-voice"),
                    Catch::Contains("\"no-such-voice\" is not an espeak-ng voice") && Catch::Contains("--voices"));
  CHECK_NOTHROW(aura::voice::check_voice("en"));
  aura::voice::Options options;
  options.settings.rate_wpm = 20;
  CHECK_THROWS_WITH(aura::voice::Voice(options, {}), Catch::Contains("expected 80..450"));
  aura::voice::Options bad_device;
  bad_device.play = true;
  bad_device.device = "no_such_pcm";
  if (aura::voice::has_alsa())
    CHECK_THROWS_WITH(aura::voice::Voice(bad_device, {}), Catch::Contains("ALSA playback device \"no_such_pcm\""));
}

TEST_CASE("the worker speaks off the caller's thread, to ALSA and to a WAV file") {
  if (!aura::voice::has_alsa()) {
    WARN("built without ALSA: playback not tested");
    return;
  }
  aura::test::TempDir dir;
  const fs::path played = dir.path() / "played.raw";
  const fs::path conf = dir.path() / "asound.conf";
  std::ofstream(conf) << "pcm.aura_out {\n  type file\n  slave.pcm { type null }\n  file \"" << played.string()
                      << "\"\n  format raw\n}\n";
  aura::voice::Options options;
  options.play = true;
  options.device = "aura_out";
  options.alsa_config = conf;
  options.wav_dir = dir.path() / "speech";
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<aura::voice::Spoken> spoken;
  {
    aura::voice::Voice voice(options, [&](const aura::voice::Spoken& s) {
      std::lock_guard lock(mutex);
      spoken.push_back(s);
      cv.notify_all();
    });
    CHECK(voice.say("Which one should I do?", "question", 12.5));
    CHECK_FALSE(voice.say("", "speech", 13.0));
    voice.drain();
  }
  REQUIRE(spoken.size() == 1);
  const auto& s = spoken[0];
  CHECK(s.error.empty());
  CHECK(s.kind == "question");
  CHECK(s.t == 12.5);
  REQUIRE(s.wav);
  REQUIRE(s.pcm);
  CHECK(fs::file_size(*s.wav) == 44 + s.pcm->samples.size() * 2);
  CHECK(s.duration_s == Approx(s.pcm->duration_s()));
  // Everything synthesised reached the device (the file PCM may add its period's padding).
  REQUIRE(fs::exists(played));
  CHECK(fs::file_size(played) >= s.pcm->samples.size() * 2);
}
