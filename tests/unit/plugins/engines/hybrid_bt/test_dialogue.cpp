// The robot's question answered (issue #23, docs/voice.md "Dialogue"): the bt-only conflict
// question, answered by a spoken "the hardener" that espeak-ng synthesises (aura_voice, the
// library) and PocketSphinx recognises (the sound monitor's recognizer and interpreter),
// becomes EXECUTE_ACTION move_hardener_to_workplace while the question's context is open,
// with the answer in the trace; outside the context, past its deadline, or naming no
// candidate, it is not an answer and the question stays.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "auraplug/sound/speech.hpp"
#include "aura/task/loader.hpp"
#include "aura/voice/voice.hpp"
#include "engine_support.hpp"
#include "temp_dir.hpp"

using aura::hybrid_bt::DecisionType;
using aura::hybrid_bt::Engine;
using aura::hybrid_bt::Mode;
using engine_test::skill_status;
using engine_test::steps_done;
using json = nlohmann::json;

namespace {

// move_hardener_to_workplace and return_resin_to_storage both eligible (test_branches.cpp).
std::vector<json> conflict() {
  return {steps_done({"start", "place_cup_on_scale", "add_resin", "add_hardener"}),
          {{"state", {{"resin_added", true}}}},
          {{"objects", {{"resin_bottle", {{"location", "workplace"}}}}}},
          skill_status("move_resin_to_workplace", "succeeded")};
}

json open_question(double asked_t, double deadline_t) {
  return {{"extensions", {{"dialogue", {{"open", true}, {"question", "Which one should I do?"}, {"asked_t", asked_t},
                                        {"deadline_t", deadline_t}}}}}};
}

// What the sound monitor writes for speech: the recognised text, interpreted.
json spoken_utterance(const std::string& text) {
  aura::test::TempDir dir;
  const auto wav = dir.path() / "answer.wav";
  aura::voice::write_wav(wav, aura::voice::synthesize(text, {"en-us", 160}));
  static const aura::task::Task task = aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup");
  aura::sound::Recognizer recognizer(task);
  const auto r = recognizer.recognize(aura::sound::read_wav_16k(wav));
  json event = {{"type", "utterance"}, {"text", r.text}, {"confidence", r.confidence}, {"channel", "speech"}};
  if (r.command) event["skill"] = r.command->skill;
  return {{"events", json::array({event})}};
}

bool trace_has(const aura::hybrid_bt::Decision& d, const std::string& text) {
  for (const auto& line : d.trace)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("a spoken \"the hardener\" answers the conflict question: the hardener skill is chosen", "[engine][dialogue]") {
  const json heard = spoken_utterance("the hardener");
  REQUIRE(heard["events"][0]["text"] == "the hardener");  // PocketSphinx, on espeak-ng's voice
  Engine engine(engine_test::tree(Mode::bt_only));

  // Asked: the conflict becomes the question, which the runtime opens at t 10.
  auto patches = conflict();
  const auto asked = engine.decide(engine_test::snapshot(patches, 10.0));
  REQUIRE(asked.type == DecisionType::ask_human);
  CHECK(asked.message.find("move_hardener_to_workplace") != std::string::npos);

  // Answered within the context.
  patches.push_back(open_question(10.0, 30.0));
  patches.push_back(heard);
  const auto answered = engine.decide(engine_test::snapshot(patches, 14.0));
  INFO(answered.to_json(false).dump(2));
  CHECK(answered.type == DecisionType::execute_action);
  CHECK(answered.action == "move_hardener_to_workplace");
  CHECK(answered.source == "dialogue:answer");
  CHECK(answered.message == "the hardener");
  CHECK(trace_has(answered, "dialogue:answer ✓ \"the hardener\" answers \"Which one should I do?\""));

  // "the resin" chooses the other one.
  auto resin = conflict();
  resin.push_back(open_question(10.0, 30.0));
  resin.push_back({{"events", json::array({{{"type", "utterance"}, {"text", "the resin"}, {"channel", "stdin"}}})}});
  CHECK(engine.decide(engine_test::snapshot(resin, 12.0)).action == "return_resin_to_storage");
}

TEST_CASE("no context, a passed deadline or an answer naming no candidate is not an answer", "[engine][dialogue]") {
  Engine engine(engine_test::tree(Mode::bt_only));
  const json hardener = {{"events", json::array({{{"type", "utterance"}, {"text", "the hardener"}}})}};
  SECTION("no question open") {
    auto patches = conflict();
    patches.push_back(hardener);
    CHECK(engine.decide(engine_test::snapshot(patches, 14.0)).type == DecisionType::ask_human);
  }
  SECTION("past the deadline") {
    auto patches = conflict();
    patches.push_back(open_question(10.0, 20.0));
    patches.push_back(hardener);
    CHECK(engine.decide(engine_test::snapshot(patches, 25.0)).type == DecisionType::ask_human);
  }
  SECTION("names no candidate") {
    auto patches = conflict();
    patches.push_back(open_question(10.0, 30.0));
    patches.push_back({{"events", json::array({{{"type", "utterance"}, {"text", "the mixing cup"}}})}});
    const auto d = engine.decide(engine_test::snapshot(patches, 14.0));
    INFO(d.to_json(false).dump(2));
    CHECK(d.type == DecisionType::ask_human);
  }
  SECTION("the skill's id, spoken") {
    auto patches = conflict();
    patches.push_back(open_question(10.0, 30.0));
    patches.push_back({{"events", json::array({{{"type", "utterance"}, {"text", "return resin to storage"}}})}});
    CHECK(engine.decide(engine_test::snapshot(patches, 14.0)).action == "return_resin_to_storage");
  }
}

TEST_CASE("hybrid mode: an answer that names no candidate goes to the model as the answer to the question",
          "[engine][dialogue][model]") {
  auto patches = conflict();
  patches.push_back(open_question(10.0, 30.0));
  patches.push_back({{"events", json::array({{{"type", "utterance"}, {"text", "the one for the mixture"}}})}});
  SECTION("the model says which candidate the words mean") {
    engine_test::FakeModel model;
    model.reply = [](const json&) {
      return engine_test::answer("EXECUTE_ACTION", "move_hardener_to_workplace", "bringing the hardener", 0.7,
                                 "the mixture needs the hardener");
    };
    Engine engine(engine_test::tree(Mode::hybrid), model.chat());
    const auto d = engine.decide(engine_test::snapshot(patches, 14.0));
    INFO(d.to_json(false).dump(2));
    REQUIRE(model.requests.size() == 1);
    const json user = json::parse(model.requests[0]["messages"][1]["content"].get<std::string>());
    CHECK(user["dialogue"]["question"] == "Which one should I do?");
    CHECK(user["dialogue"]["answer"] == "the one for the mixture");
    CHECK(user["situation"]["why"] == "conflict");
    CHECK(user["situation"]["asked_by_human"] == true);
    CHECK(d.type == DecisionType::execute_action);
    CHECK(d.action == "move_hardener_to_workplace");
    CHECK(d.source == "dialogue:model");  // the runtime closes the question on it
    CHECK(d.message == "the one for the mixture");
    CHECK(trace_has(d, "dialogue:model ✓ conflict (answer \"the one for the mixture\" to \"Which one should I do?\")"));
    CHECK(trace_has(d, "the mixture needs the hardener"));
  }
  SECTION("the model finds no candidate in them: WAIT, and the skill list stays untouched") {
    engine_test::FakeModel model;
    model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr, "", 0.6, "names neither bottle"); };
    Engine engine(engine_test::tree(Mode::hybrid), model.chat());
    const auto d = engine.decide(engine_test::snapshot(patches, 14.0));
    CHECK(d.type == DecisionType::wait);
    CHECK(d.source == "dialogue:model");
  }
  SECTION("an answer the words settle never reaches the model") {
    auto named = conflict();
    named.push_back(open_question(10.0, 30.0));
    named.push_back({{"events", json::array({{{"type", "utterance"}, {"text", "the hardener"}}})}});
    engine_test::FakeModel model;  // throws if called
    Engine engine(engine_test::tree(Mode::hybrid), model.chat());
    const auto d = engine.decide(engine_test::snapshot(named, 14.0));
    CHECK(d.source == "dialogue:answer");
    CHECK(model.requests.empty());
  }
  SECTION("with no question open, the conflict is the model's as before (no dialogue in the request)") {
    auto plain = conflict();
    engine_test::FakeModel model;
    model.reply = [](const json&) { return engine_test::answer("WAIT", nullptr); };
    Engine engine(engine_test::tree(Mode::hybrid), model.chat());
    const auto d = engine.decide(engine_test::snapshot(plain, 14.0));
    REQUIRE(model.requests.size() == 1);
    const json user = json::parse(model.requests[0]["messages"][1]["content"].get<std::string>());
    CHECK_FALSE(user.contains("dialogue"));
    CHECK(d.source == "fallback:llm");
  }
}
