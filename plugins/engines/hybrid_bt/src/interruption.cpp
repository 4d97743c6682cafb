#include "auraplug/hybrid_bt/interruption.hpp"

#include <algorithm>
#include <cctype>
#include <limits>

#include "auraplug/hybrid_bt/tree.hpp"

namespace aura::hybrid_bt {

namespace {

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }

// The text's words, lower case (a word: letters and digits; anything else, '_' included,
// separates, so the key "bring_resin" has the words "bring" and "resin").
std::vector<std::string> words_of(std::string_view text) {
  std::vector<std::string> out;
  std::string word;
  for (char c : text) {
    if (is_word_char(c)) {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!word.empty()) {
      out.push_back(std::move(word));
      word.clear();
    }
  }
  if (!word.empty()) out.push_back(std::move(word));
  return out;
}

bool is_filler(std::string_view word) {
  return std::find(std::begin(kFillerWords), std::end(kFillerWords), word) != std::end(kFillerWords);
}

std::string_view started_by(const SnapshotView& view, const std::string& skill) {
  const auto& snapshot = view.json();
  const auto ext = snapshot.find("extensions");
  if (ext == snapshot.end() || !ext->is_object()) return {};
  const auto skills = ext->find("skills");
  if (skills == ext->end() || !skills->is_object()) return {};
  const auto entry = skills->find(skill);
  if (entry == skills->end() || !entry->is_object()) return {};
  const auto by = entry->find("started_by");
  return by != entry->end() && by->is_string() ? std::string_view(by->get_ref<const std::string&>()) : std::string_view();
}

constexpr std::size_t kNotReactive = std::numeric_limits<std::size_t>::max();

// The reactive rank of what started a run: a rule's index, the action_mapping leaf after
// every rule, anything else (dispatch, fallback, unknown) below every reactive leaf.
std::size_t rank_of(const CompiledTree& tree, std::string_view source) {
  for (std::size_t i = 0; i < tree.reactive.size(); ++i)
    if (source == tree.reactive[i].label) return i;
  if (source == kActionMappingLabel) return tree.reactive.size();
  return kNotReactive;
}

}  // namespace

std::vector<MappedPhrase> compile_phrases(const CompiledTree& tree) {
  std::vector<MappedPhrase> out;
  for (const auto& [key, skill_id] : tree.task->profile.action_mapping) {
    const SkillLeaf* leaf = tree.find_skill(skill_id);
    if (!leaf || is_template(*leaf->skill)) continue;
    MappedPhrase phrase{key, words_of(key), static_cast<std::size_t>(leaf - tree.skills.data())};
    if (!phrase.words.empty()) out.push_back(std::move(phrase));
  }
  return out;
}

bool names_phrase(std::string_view text, const std::vector<std::string>& words) {
  if (words.empty()) return false;
  const std::vector<std::string> said = words_of(text);
  for (std::size_t start = 0; start < said.size(); ++start) {
    if (said[start] != words[0]) continue;
    std::size_t next = 1;
    for (std::size_t at = start + 1; at < said.size() && next < words.size(); ++at) {
      if (said[at] == words[next]) ++next;
      else if (!is_filler(said[at])) break;
    }
    if (next == words.size()) return true;
  }
  return false;
}

Interruption check_interruption(const CompiledTree& tree, const SnapshotView& view, std::size_t rank,
                                const task::Skill& skill) {
  Interruption out;
  if (view.robot_status() != "busy") return out;
  for (const auto& leaf : tree.skills) {
    if (view.skill_run(leaf.skill->id).status == "running") {
      out.running = leaf.skill;
      break;
    }
  }
  if (!out.running) return out;
  out.started_by = started_by(view, out.running->id);
  if (out.running->id == skill.id) out.why_not = "it is this skill";
  else if (!task::interruptible(*tree.task, *out.running)) out.why_not = "not interruptible: it finishes first";
  else if (out.started_by == "operator") out.why_not = "an operator started it";
  else if (rank_of(tree, out.started_by) <= rank)
    out.why_not = std::string("started by ").append(out.started_by).append(", of equal or higher priority");
  else out.allowed = true;
  return out;
}

}  // namespace aura::hybrid_bt
