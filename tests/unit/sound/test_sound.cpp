// The sound monitor's parts on hand_layup: the grammar generated from its catalog, the WAV
// reader, and recognition of phrasings espeak-ng speaks at test time (the accuracy over
// them is printed and must be at least 5 of 6).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>

#include "aura/sound/speech.hpp"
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

TEST_CASE("bad WAV files are refused with the file and what is wrong") {
  aura::test::TempDir dir;
  std::ofstream(dir.path() / "text.wav") << "not a wav";
  CHECK_THROWS_WITH(aura::sound::read_wav_16k(dir.path() / "text.wav"), Catch::Matchers::Contains("expected a WAV file"));
  CHECK_THROWS_AS(aura::sound::read_wav_16k(dir.path() / "missing.wav"), aura::sound::SoundError);
  const auto samples = aura::sound::read_wav_16k(speak(dir.path(), "stop"));
  CHECK(samples.size() > 4000);  // espeak-ng's 22050 Hz resampled to 16 kHz: a fraction of a second at least
}
