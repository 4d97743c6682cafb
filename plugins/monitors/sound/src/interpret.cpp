#include "auraplug/sound/interpret.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

namespace aura::sound {
namespace {

std::vector<std::string> split(std::string_view text, char by) {
  std::vector<std::string> out;
  std::string word;
  for (char c : text) {
    if (c == by) {
      if (!word.empty()) out.push_back(std::move(word));
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) out.push_back(std::move(word));
  return out;
}

std::string join(const std::vector<std::string>& words, std::size_t from = 0, std::size_t to = std::string::npos) {
  std::string out;
  for (std::size_t i = from; i < std::min(to, words.size()); ++i) out += (out.empty() ? "" : " ") + words[i];
  return out;
}

// The names of a kind of thing: each id's words, and each word of an id that no other id
// of the kind has. Names with a word outside `known` (when not empty) are left out.
std::vector<Name> names_of(const std::vector<std::string>& ids, const std::set<std::string>& known) {
  std::map<std::string, int> uses;
  for (const auto& id : ids) {
    const auto words = split(id, '_');
    for (const auto& w : std::set<std::string>(words.begin(), words.end())) ++uses[w];
  }
  const auto usable = [&](const std::vector<std::string>& words) {
    return !words.empty() && (known.empty() || std::all_of(words.begin(), words.end(), [&](const auto& w) { return known.count(w) > 0; }));
  };
  std::vector<Name> out;
  for (const auto& id : ids) {
    const auto words = split(id, '_');
    if (usable(words)) out.push_back({join(words), id});
    if (words.size() < 2) continue;
    for (const auto& w : words)
      if (uses[w] == 1 && usable({w})) out.push_back({w, id});
  }
  return out;
}

std::string alternatives(const std::vector<std::string>& phrases) {
  std::string out;
  for (const auto& p : std::set<std::string>(phrases.begin(), phrases.end())) out += (out.empty() ? "" : " | ") + p;
  return out;
}

const std::set<std::string> kVerbs = {"bring", "fetch", "get", "hand"};
const std::set<std::string> kAdverbs = {"already", "now", "still", "back"};
const std::set<std::string> kPrepositions = {"on", "at", "in"};

// Lower-case words; anything but ASCII letters and digits separates them ("roller's" ->
// "roller s", and "s" counts as "is").
std::vector<std::string> words_of_text(std::string_view text) {
  std::string clean;
  clean.reserve(text.size());
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    clean += std::isalnum(u) && u < 128 ? static_cast<char>(std::tolower(u)) : ' ';
  }
  auto words = split(clean, ' ');
  // Politeness around the sentence: "please", "can you ...", "... please", "thanks".
  const std::set<std::string> lead = {"please", "can", "could", "would", "will", "you", "kindly"};
  const std::set<std::string> tail = {"please", "thanks", "thank", "you"};
  std::size_t from = 0, to = words.size();
  while (from < to && lead.count(words[from])) ++from;
  while (to > from && tail.count(words[to - 1])) --to;
  return {words.begin() + static_cast<std::ptrdiff_t>(from), words.begin() + static_cast<std::ptrdiff_t>(to)};
}

// The longest name whose words start at `at`; advances `at` past it.
const Name* name_at(const std::vector<Name>& names, const std::vector<std::string>& words, std::size_t& at) {
  const Name* best = nullptr;
  std::size_t best_len = 0;
  for (const auto& n : names) {
    const auto parts = split(n.phrase, ' ');
    if (parts.size() <= best_len || at + parts.size() > words.size()) continue;
    if (std::equal(parts.begin(), parts.end(), words.begin() + static_cast<std::ptrdiff_t>(at))) {
      best = &n;
      best_len = parts.size();
    }
  }
  at += best_len;
  return best;
}

void skip(const std::vector<std::string>& words, std::size_t& at, const std::set<std::string>& optional) {
  while (at < words.size() && optional.count(words[at])) ++at;
}

std::optional<Command> command_of(const Grammar& g, const std::vector<std::string>& w) {
  if (w.empty() || !kVerbs.count(w[0])) return std::nullopt;
  std::size_t at = 1;
  skip(w, at, {"me"});
  skip(w, at, {"the"});
  const std::string rest = join(w, at);
  for (const auto& c : g.commands)
    if (c.phrase == rest) return c;
  return std::nullopt;
}

std::optional<Context> context_of(const Grammar& g, const std::vector<std::string>& w) {
  std::size_t at = 0;
  if (w.size() >= 2 && w[0] == "i" && (w[1] == "put" || w[1] == "placed")) {
    at = 2;
    skip(w, at, {"the"});
    const Name* object = name_at(g.objects, w, at);
    if (!object) return std::nullopt;
    skip(w, at, kAdverbs);
    if (at >= w.size() || !kPrepositions.count(w[at])) return std::nullopt;
    ++at;
    skip(w, at, {"the"});
    const Name* place = name_at(g.places, w, at);
    if (!place || at != w.size()) return std::nullopt;
    return Context{object->id, place->id};
  }
  skip(w, at, {"the"});
  const Name* object = name_at(g.objects, w, at);
  if (!object || at >= w.size() || (w[at] != "is" && w[at] != "s" && w[at] != "are")) return std::nullopt;
  ++at;
  skip(w, at, kAdverbs);
  if (at >= w.size() || !kPrepositions.count(w[at])) return std::nullopt;
  ++at;
  skip(w, at, {"the"});
  const Name* place = name_at(g.places, w, at);
  skip(w, at, kAdverbs);
  if (!place || at != w.size()) return std::nullopt;
  return Context{object->id, place->id};
}

}  // namespace

Grammar make_grammar(const task::Task& task, const std::vector<std::string>& dictionary) {
  const std::set<std::string> known(dictionary.begin(), dictionary.end());
  Grammar g;
  std::vector<std::string> object_ids, place_ids;
  for (const auto& o : task.scene.objects) object_ids.push_back(o.id);
  for (const auto& r : task.scene.regions) place_ids.push_back(r.id);
  for (const auto& a : task.scene.agents) place_ids.push_back(a.id);
  g.objects = names_of(object_ids, known);
  g.places = names_of(place_ids, known);

  std::set<std::string> commanded;
  for (const auto& skill : task.skills) {
    if (skill.category != "transport") continue;
    for (const auto& effect : skill.effects) {
      const auto dot = effect.field.find('.');
      if (dot == std::string::npos || effect.field.substr(dot + 1) != "location") continue;
      const std::string object = effect.field.substr(0, dot);
      const task::Object* o = task.scene.find_object(object);
      if (!o || commanded.count(object) || task::format_value(effect.value) == o->location) continue;
      bool named = false;
      for (const auto& n : g.objects)
        if (n.id == object) {
          g.commands.push_back({n.phrase, object, skill.id});
          named = true;
        }
      if (named) commanded.insert(object);
    }
  }

  std::vector<std::string> items, objects, places;
  for (const auto& c : g.commands) items.push_back(c.phrase);
  for (const auto& n : g.objects) objects.push_back(n.phrase);
  for (const auto& n : g.places) places.push_back(n.phrase);
  std::ostringstream s;
  s << "#JSGF V1.0;\ngrammar aura;\n";
  std::vector<std::string> sentences;
  if (!items.empty()) {
    s << "<item> = " << alternatives(items) << ";\n";
    sentences.push_back("((bring | fetch | get | hand) [me] the <item>)");
  }
  if (!objects.empty() && !places.empty()) {
    s << "<object> = " << alternatives(objects) << ";\n<place> = " << alternatives(places) << ";\n";
    sentences.push_back("(the <object> is [already] (on | at | in) the <place>)");
    sentences.push_back("(i put the <object> (on | at | in) the <place>)");
  }
  // Answers to the robot's questions (docs/voice.md "Dialogue"): "the hardener", "yes".
  if (!objects.empty()) {
    if (places.empty()) s << "<object> = " << alternatives(objects) << ";\n";
    sentences.push_back("(the <object>)");
  }
  sentences.push_back("yes");
  sentences.push_back("no");
  sentences.push_back("stop");
  std::string all;
  for (const auto& x : sentences) all += (all.empty() ? "" : " | ") + x;
  s << "public <utterance> = " << all << ";\n";
  g.jsgf = s.str();
  return g;
}

Meaning interpret(const Grammar& grammar, std::string_view text) {
  const auto words = words_of_text(text);
  Meaning m;
  m.command = command_of(grammar, words);
  if (!m.command) m.context = context_of(grammar, words);
  return m;
}

}  // namespace aura::sound
