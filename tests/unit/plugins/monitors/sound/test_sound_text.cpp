// The sound monitor's text side on hand_layup, without a recognizer: the vocabulary and
// the JSGF grammar made from the task, interpret() on commands, context statements and
// text that means neither, and the energy endpointer on synthetic signals.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "auraplug/sound/endpoint.hpp"
#include "auraplug/sound/interpret.hpp"
#include "aura/task/loader.hpp"

namespace {

const aura::task::Task& task() {
  static const aura::task::Task t = aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup");
  return t;
}

const aura::sound::Grammar& grammar() {
  static const aura::sound::Grammar g = aura::sound::make_grammar(task(), {});
  return g;
}

std::string skill_of(const std::string& text) {
  const auto m = aura::sound::interpret(grammar(), text);
  return m.command ? m.command->skill : "";
}

std::string context_of(const std::string& text) {
  const auto m = aura::sound::interpret(grammar(), text);
  return m.context ? m.context->object + "@" + m.context->location : "";
}

std::vector<std::int16_t> tone(double seconds, double amplitude) {
  std::vector<std::int16_t> out(static_cast<std::size_t>(seconds * 16000));
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<std::int16_t>(std::lround(amplitude * 32767 * std::sin(2 * M_PI * 440 * static_cast<double>(i) / 16000)));
  return out;
}

void append(std::vector<std::int16_t>& to, const std::vector<std::int16_t>& more) { to.insert(to.end(), more.begin(), more.end()); }

}  // namespace

TEST_CASE("the vocabulary: transported objects as commands, every object and place for context") {
  std::map<std::string, std::string> commands;
  for (const auto& c : grammar().commands) commands[c.phrase] = c.skill;
  CHECK(commands.at("resin bottle") == "move_resin_to_workplace");
  CHECK(commands.at("resin") == "move_resin_to_workplace");  // a word no other object has
  CHECK(commands.at("hardener") == "move_hardener_to_workplace");
  CHECK(commands.at("roller") == "move_roller_to_workplace");
  CHECK(commands.count("bottle") == 0);  // two objects share it
  CHECK(commands.count("mold") == 0);    // never transported
  std::map<std::string, std::string> places;
  for (const auto& n : grammar().places) places[n.phrase] = n.id;
  CHECK(places.at("storage") == "storage_area");
  CHECK(places.at("storage area") == "storage_area");
  CHECK(places.at("workplace") == "workplace");
  CHECK(places.at("human") == "human");
  CHECK(grammar().jsgf.find("<place> = ") != std::string::npos);
  CHECK(grammar().jsgf.find("the <object> is [already] (on | at | in) the <place>") != std::string::npos);
  // A dictionary without "hardener" leaves its names out of commands and context alike.
  const auto small = aura::sound::make_grammar(task(), {"resin", "bottle", "roller", "storage", "area"});
  for (const auto& c : small.commands) CHECK(c.object != "hardener_bottle");
  for (const auto& n : small.objects) CHECK(n.id != "hardener_bottle");
  for (const auto& n : small.places) CHECK(n.id != "workplace");
}

TEST_CASE("commands map to their skill whatever the case, punctuation and politeness") {
  CHECK(skill_of("bring the roller") == "move_roller_to_workplace");
  CHECK(skill_of("bring me the roller") == "move_roller_to_workplace");
  CHECK(skill_of("Could you hand me the Roller, please?") == "move_roller_to_workplace");
  CHECK(skill_of("  FETCH the resin bottle!! ") == "move_resin_to_workplace");
  CHECK(skill_of("get hardener bottle") == "move_hardener_to_workplace");
  CHECK(skill_of("please get me the hardener thank you") == "move_hardener_to_workplace");
  // Not commands: another verb, an object no skill transports, extra words, nothing.
  CHECK(skill_of("throw the roller") == "");
  CHECK(skill_of("bring the mold") == "");
  CHECK(skill_of("bring the roller and the resin") == "");
  CHECK(skill_of("bring the bottle") == "");
  CHECK(skill_of("stop") == "");
  CHECK(skill_of("") == "");
  CHECK(skill_of("\xff\xfe bring \x01 the roller") == "move_roller_to_workplace");  // bytes outside ASCII separate words
}

TEST_CASE("context statements map to an object's location") {
  CHECK(context_of("the hardener bottle is already on the workplace") == "hardener_bottle@workplace");
  CHECK(context_of("The resin bottle is at the storage.") == "resin_bottle@storage_area");
  CHECK(context_of("the hardener is already on the workplace") == "hardener_bottle@workplace");
  CHECK(context_of("the roller's back in the storage area") == "roller@storage_area");
  CHECK(context_of("roller is on the workplace now") == "roller@workplace");
  CHECK(context_of("I put the mixing cup on the storage") == "mixing_cup@storage_area");
  CHECK(context_of("the roller is with the human") == "");  // "with" is not a preposition of the grammar
  CHECK(context_of("the roller is at the human") == "roller@human");
  // Not context: an unknown object or place, an unknown verb, trailing words.
  CHECK(context_of("the bottle is on the workplace") == "");
  CHECK(context_of("the roller is on the bench") == "");
  CHECK(context_of("the roller was on the workplace") == "");
  CHECK(context_of("the roller is on the workplace and clean") == "");
  CHECK(context_of("is on the workplace") == "");
  // A command is never read as context, nor the other way round.
  CHECK(aura::sound::interpret(grammar(), "bring the roller").context == std::nullopt);
  CHECK(aura::sound::interpret(grammar(), "the roller is on the workplace").command == std::nullopt);
}

TEST_CASE("the endpointer cuts utterances at trailing silence and drops clicks") {
  aura::sound::EndpointConfig config;  // -35 dBFS, 0.2 s speech, 0.5 s trailing silence
  aura::sound::Endpointer e(config);
  std::vector<std::int16_t> stream = tone(1.0, 0.0);
  append(stream, tone(0.8, 0.3));  // about -13 dBFS
  append(stream, tone(1.0, 0.0));
  append(stream, tone(0.06, 0.5));  // a click: 3 frames
  append(stream, tone(1.0, 0.0));
  append(stream, tone(0.5, 0.2));
  append(stream, tone(0.7, 0.0));
  std::vector<std::vector<std::int16_t>> cut;
  // Odd chunk sizes: frames span pushes.
  for (std::size_t at = 0; at < stream.size(); at += 777) {
    for (auto& u : e.push(stream.data() + at, std::min<std::size_t>(777, stream.size() - at))) cut.push_back(std::move(u));
  }
  REQUIRE(cut.size() == 2);
  // 0.2 s pre-roll + 0.8 s tone + 0.5 s of silence, within a frame.
  CHECK(static_cast<double>(cut[0].size()) / 16000 == Approx(1.5).margin(0.03));
  CHECK(static_cast<double>(cut[1].size()) / 16000 == Approx(1.2).margin(0.03));
  CHECK(e.finish() == std::nullopt);

  // A quieter threshold misses nothing; a stricter one hears only the loud tone.
  config.threshold_dbfs = -12.0;
  aura::sound::Endpointer strict(config);
  std::size_t heard = strict.push(stream.data(), stream.size()).size();
  CHECK(heard == 0);  // -13 and -17 dBFS are below -12 (the click is too short)
  // max_utterance_s cuts a long one; finish() hands over the rest.
  config.threshold_dbfs = -35.0;
  config.max_utterance_s = 0.5;
  aura::sound::Endpointer bounded(config);
  const auto long_tone = tone(1.3, 0.3);
  CHECK(bounded.push(long_tone.data(), long_tone.size()).size() == 2);
  CHECK(bounded.finish().has_value());
  CHECK(aura::sound::Endpointer::dbfs(long_tone.data(), long_tone.size()) == Approx(20 * std::log10(0.3 / std::sqrt(2.0))).margin(0.1));
}
