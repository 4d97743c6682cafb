// The sound monitor's parts on hand_layup: the grammar generated from its catalog, the WAV
// reader, recognition of commands and context statements espeak-ng speaks at test time
// (the accuracy over them is printed; the test requires a floor), and, with ALSA, the
// microphone path on the real ALSA library: a `type file` PCM of a test-local ALSA
// configuration plays espeak-ng speech (16 kHz raw) as capture data over a `null` slave.
#include <catch2/catch.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <mutex>

#include "auraplug/sound/speech.hpp"
#ifdef AURA_SOUND_ALSA
#include "auraplug/sound/alsa_capture.hpp"
#endif
#include "aura/task/loader.hpp"
#include "temp_dir.hpp"

namespace {

const aura::task::Task& task() {
  static const aura::task::Task t = aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup");
  return t;
}

std::filesystem::path speak(const std::filesystem::path& dir, const std::string& text) {
  const auto wav = dir / (std::to_string(std::hash<std::string>{}(text)) + ".wav");
  const std::string command = std::string("'") + AURA_ESPEAK_NG + "' -w '" + wav.string() + "' '" + text + "'";
  REQUIRE(std::system(command.c_str()) == 0);
  return wav;
}

}  // namespace

TEST_CASE("the grammar names the objects transport skills move away, each with its skill") {
  const auto g = aura::sound::make_grammar(task(), {});
  std::map<std::string, std::string> skill_of;
  for (const auto& c : g.commands) skill_of[c.object] = c.skill;
  CHECK(skill_of.at("resin_bottle") == "move_resin_to_workplace");
  CHECK(skill_of.at("hardener_bottle") == "move_hardener_to_workplace");
  CHECK(skill_of.at("roller") == "move_roller_to_workplace");
  CHECK(g.jsgf.find("resin bottle") != std::string::npos);
  // A dictionary without "hardener" leaves that object out.
  const auto small = aura::sound::make_grammar(task(), {"resin", "bottle", "roller"});
  for (const auto& c : small.commands) CHECK(c.object != "hardener_bottle");
}

TEST_CASE("spoken commands are recognised and mapped to their skill") {
  aura::test::TempDir dir;
  aura::sound::Recognizer recognizer(task());
  const std::pair<const char*, const char*> phrasings[] = {
      {"bring me the roller", "move_roller_to_workplace"},      {"bring the roller", "move_roller_to_workplace"},
      {"fetch the resin bottle", "move_resin_to_workplace"},    {"bring me the resin bottle", "move_resin_to_workplace"},
      {"get the hardener bottle", "move_hardener_to_workplace"}, {"hand me the hardener bottle", "move_hardener_to_workplace"}};
  int right = 0;
  for (const auto& [text, skill] : phrasings) {
    const auto r = recognizer.recognize(aura::sound::read_wav_16k(speak(dir.path(), text)));
    if (r.command && r.command->skill == skill) ++right;
    else WARN("misheard \"" << text << "\" as \"" << r.text << "\"");
  }
  WARN("command accuracy over " << std::size(phrasings) << " espeak-ng phrasings: " << right);
  CHECK(right >= 5);
}

TEST_CASE("spoken context statements become an object's location") {
  aura::test::TempDir dir;
  aura::sound::Recognizer recognizer(task());
  struct Case {
    const char* text;
    const char* object;
    const char* location;
  };
  const Case phrasings[] = {{"the hardener bottle is already on the workplace", "hardener_bottle", "workplace"},
                            {"the resin bottle is at the storage", "resin_bottle", "storage_area"},
                            {"the roller is on the workplace", "roller", "workplace"},
                            {"the hardener is already at the storage area", "hardener_bottle", "storage_area"},
                            {"i put the resin bottle on the workplace", "resin_bottle", "workplace"},
                            {"the mixing cup is on the storage", "mixing_cup", "storage_area"}};
  int right = 0;
  for (const auto& c : phrasings) {
    const auto r = recognizer.recognize(aura::sound::read_wav_16k(speak(dir.path(), c.text)));
    if (r.context && r.context->object == c.object && r.context->location == c.location) ++right;
    else WARN("misheard \"" << c.text << "\" as \"" << r.text << "\"");
    CHECK(!r.command);
  }
  WARN("context accuracy over " << std::size(phrasings) << " espeak-ng phrasings: " << right);
  CHECK(right >= 5);
  // The first one, the issue's example, must be right.
  const auto first = recognizer.recognize(aura::sound::read_wav_16k(speak(dir.path(), phrasings[0].text)));
  REQUIRE(first.context);
  CHECK(first.context->object == "hardener_bottle");
  CHECK(first.context->location == "workplace");
}

// The wider measurement of docs/monitors.md, on demand (hidden: `test_sound "[accuracy]"`):
// 14 phrasings (8 commands, 6 context statements) in 4 espeak-ng voices at 2 speeds.
TEST_CASE("accuracy over voices and speeds", "[.][accuracy]") {
  aura::test::TempDir dir;
  aura::sound::Recognizer recognizer(task());
  const std::pair<const char*, const char*> phrasings[] = {
      {"bring me the roller", "move_roller_to_workplace"},
      {"bring the roller", "move_roller_to_workplace"},
      {"fetch the resin bottle", "move_resin_to_workplace"},
      {"bring me the resin bottle", "move_resin_to_workplace"},
      {"get the hardener bottle", "move_hardener_to_workplace"},
      {"hand me the hardener bottle", "move_hardener_to_workplace"},
      {"get me the resin", "move_resin_to_workplace"},
      {"fetch the hardener", "move_hardener_to_workplace"},
      {"the hardener bottle is already on the workplace", "hardener_bottle@workplace"},
      {"the resin bottle is at the storage", "resin_bottle@storage_area"},
      {"the roller is on the workplace", "roller@workplace"},
      {"the hardener is already at the storage area", "hardener_bottle@storage_area"},
      {"i put the resin bottle on the workplace", "resin_bottle@workplace"},
      {"the mixing cup is on the storage", "mixing_cup@storage_area"}};
  int commands = 0, contexts = 0, total = 0;
  for (const char* voice : {"en-us", "en", "en-us+f3", "en+m3"}) {
    for (int speed : {150, 175}) {
      for (const auto& [text, want] : phrasings) {
        const auto wav = dir.path() / "x.wav";
        const std::string command = std::string("'") + AURA_ESPEAK_NG + "' -v " + voice + " -s " + std::to_string(speed) +
                                    " -w '" + wav.string() + "' '" + text + "'";
        REQUIRE(std::system(command.c_str()) == 0);
        const auto r = recognizer.recognize(aura::sound::read_wav_16k(wav));
        const std::string got = r.command ? r.command->skill : r.context ? r.context->object + "@" + r.context->location : "";
        ++total;
        if (got != want) WARN(voice << " at " << speed << " wpm: \"" << text << "\" heard as \"" << r.text << "\"");
        else (r.command ? commands : contexts)++;
      }
    }
  }
  WARN("commands " << commands << " of 64, context statements " << contexts << " of 48, all " << commands + contexts
                   << " of " << total);
  CHECK(commands + contexts >= 100);
}

#ifdef AURA_SOUND_ALSA
namespace {

// espeak-ng's WAV at 16 kHz as raw S16 samples, with a second of silence around it.
std::filesystem::path raw_speech(const std::filesystem::path& dir, const std::string& text) {
  auto pcm = aura::sound::read_wav_16k(speak(dir, text));
  std::vector<std::int16_t> padded(16000, 0);
  padded.insert(padded.end(), pcm.begin(), pcm.end());
  padded.insert(padded.end(), 16000, 0);
  const auto raw = dir / "speech.raw";
  std::ofstream(raw, std::ios::binary).write(reinterpret_cast<const char*>(padded.data()),
                                             static_cast<std::streamsize>(padded.size() * 2));
  return raw;
}

std::filesystem::path alsa_config(const std::filesystem::path& dir, const std::filesystem::path& raw) {
  const auto file = dir / "asound.conf";
  std::ofstream(file) << "pcm.aura_test {\n  type file\n  slave.pcm { type null }\n  file \"/dev/null\"\n  infile \""
                      << raw.string() << "\"\n  format raw\n}\n";
  return file;
}

}  // namespace

TEST_CASE("microphone input: ALSA capture, endpointing and recognition") {
  aura::test::TempDir dir;
  aura::sound::Recognizer recognizer(task());
  aura::sound::AlsaInput input;
  input.device = "aura_test";
  input.config_file = alsa_config(dir.path(), raw_speech(dir.path(), "bring me the resin bottle"));
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<aura::sound::Recognition> heard;
  std::vector<std::string> errors;
  {
    aura::sound::AlsaCapture capture(
        input,
        [&](std::vector<std::int16_t> pcm) {
          auto r = recognizer.recognize(pcm);
          std::lock_guard lock(mutex);
          heard.push_back(std::move(r));
          cv.notify_all();
        },
        [&](const std::string& e) {
          std::lock_guard lock(mutex);
          errors.push_back(e);
          cv.notify_all();
        });
    capture.start();
    std::unique_lock lock(mutex);
    cv.wait_for(lock, std::chrono::seconds(20), [&] { return !heard.empty() || !errors.empty(); });
  }
  INFO((errors.empty() ? "" : errors[0]));
  REQUIRE(heard.size() == 1);  // after the file, the null slave gives silence: one utterance
  CHECK(heard[0].text == "bring me the resin bottle");
  REQUIRE(heard[0].command);
  CHECK(heard[0].command->skill == "move_resin_to_workplace");
}

TEST_CASE("microphone input: a device that is not there is refused, naming it") {
  aura::test::TempDir dir;
  aura::sound::AlsaInput input;
  input.device = "no_such_pcm";
  input.config_file = alsa_config(dir.path(), dir.path() / "none.raw");
  const auto none = [](std::vector<std::int16_t>) {};
  const auto ignore = [](const std::string&) {};
  CHECK_THROWS_WITH(aura::sound::AlsaCapture(input, none, ignore),
                    Catch::Matchers::Contains("ALSA device \"no_such_pcm\"") && Catch::Matchers::Contains("not available"));
  input.config_file = dir.path() / "missing.conf";
  CHECK_THROWS_WITH(aura::sound::AlsaCapture(input, none, ignore), Catch::Matchers::Contains("cannot open the configuration file"));
  std::ofstream(dir.path() / "bad.conf") << "pcm.x { type file ";
  input.config_file = dir.path() / "bad.conf";
  CHECK_THROWS_WITH(aura::sound::AlsaCapture(input, none, ignore), Catch::Matchers::Contains("does not parse"));
}
#endif

TEST_CASE("bad WAV files are refused with the file and what is wrong") {
  aura::test::TempDir dir;
  std::ofstream(dir.path() / "text.wav") << "not a wav";
  CHECK_THROWS_WITH(aura::sound::read_wav_16k(dir.path() / "text.wav"), Catch::Matchers::Contains("expected a WAV file"));
  CHECK_THROWS_AS(aura::sound::read_wav_16k(dir.path() / "missing.wav"), aura::sound::SoundError);
  const auto samples = aura::sound::read_wav_16k(speak(dir.path(), "stop"));
  CHECK(samples.size() > 4000);  // espeak-ng's 22050 Hz resampled to 16 kHz: a fraction of a second at least
}
