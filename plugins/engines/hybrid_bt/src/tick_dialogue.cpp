// The answer to the robot's open question (tick.hpp; docs/voice.md "Dialogue").
//
// While extensions.dialogue is open (the runtime opened it on an ASK_HUMAN and its deadline
// has not passed), an utterance of this cycle answers a conflict when it names exactly one
// of the eligible skills: by the utterance's mapped "skill", by the skill's id spoken
// ("move hardener to workplace"), or by a word of an object the skill touches that no other
// candidate touches ("the hardener" -> hardener_bottle -> move_hardener_to_workplace).
// "yes" chooses the only candidate. An answer that names none, or several, is not one: the
// question stays (bt-only), or, in hybrid mode, the words go to the model as the person's
// answer to that question (free_answer), which says which candidate they mean, or WAIT.
#include <cctype>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "tick.hpp"

namespace aura::hybrid_bt {
namespace {

std::vector<std::string> words_of(std::string_view text) {
  std::vector<std::string> out;
  std::string word;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (!word.empty()) out.push_back(std::move(word)), word.clear();
  }
  if (!word.empty()) out.push_back(std::move(word));
  return out;
}

std::string spaced(std::string id) {
  for (char& c : id)
    if (c == '_') c = ' ';
  return id;
}

// The open question, or nullptr.
const nlohmann::json* open_question(const nlohmann::json& snapshot, double t) {
  const auto ext = snapshot.find("extensions");
  if (ext == snapshot.end() || !ext->is_object()) return nullptr;
  const auto d = ext->find("dialogue");
  if (d == ext->end() || !d->is_object() || !d->value("open", false)) return nullptr;
  const auto deadline = d->find("deadline_t");
  if (deadline != d->end() && deadline->is_number() && t > deadline->get<double>() + 1e-9) return nullptr;
  return &*d;
}

}  // namespace

bool Tick::dialogue_answer(const ModelSituation& situation) {
  const nlohmann::json* question = open_question(view_.json(), view_.t());
  if (!question || situation.candidates.empty()) return false;
  // Which candidates each object word names.
  std::map<std::string, std::set<std::size_t>> by_word;
  for (std::size_t c : situation.candidates)
    for (const auto& object : tree_.skills[c].touched_objects)
      for (const auto& w : words_of(spaced(object))) by_word[w].insert(c);
  const auto& events = view_.events();
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (handled_[i] || event_string(events[i], "type") != "utterance") continue;
    const std::string text(event_string(events[i], "text"));
    const std::string mapped(event_string(events[i], "skill"));
    const auto heard = words_of(text);
    std::set<std::size_t> named;
    for (std::size_t c : situation.candidates) {
      const std::string& id = tree_.skills[c].skill->id;
      if (id == mapped || words_of(spaced(id)) == heard) named.insert(c);
    }
    if (named.empty())
      for (const auto& w : heard)
        if (auto it = by_word.find(w); it != by_word.end() && it->second.size() == 1) named.insert(*it->second.begin());
    if (named.empty() && heard == std::vector<std::string>{"yes"} && situation.candidates.size() == 1)
      named.insert(situation.candidates.front());
    if (named.size() != 1) continue;
    const SkillLeaf& leaf = tree_.skills[*named.begin()];
    handled_[i] = true;
    path_.decided = Branch::fallback;
    writer_.dialogue_answer(question->value("question", std::string()), text, leaf.skill->id);
    decide(DecisionType::execute_action, "dialogue:answer", text, 1.0, leaf.skill, &leaf.target);
    return true;
  }
  return false;
}

bool Tick::free_answer(ModelSituation& situation) {
  const nlohmann::json* question = open_question(view_.json(), view_.t());
  if (!question) return false;
  const auto& events = view_.events();
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (handled_[i] || event_string(events[i], "type") != "utterance") continue;
    handled_[i] = true;
    situation.answer = DialogueAnswer{question->value("question", std::string()), std::string(event_string(events[i], "text"))};
    situation.detail = "answer \"" + situation.answer->text + "\" to \"" + situation.answer->question + "\"";
    situation.asked_by_human = true;
    return true;
  }
  return false;
}

}  // namespace aura::hybrid_bt
