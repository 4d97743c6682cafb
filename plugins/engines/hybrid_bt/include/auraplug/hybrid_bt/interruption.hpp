// auraplug/hybrid_bt/interruption.hpp -- the person's spoken requests (action_mapping
// phrases) and when a reactive decision may interrupt the running skill.
//
// Phrases. Every action_mapping key that maps to a plain skill (not a template, which
// needs arguments) is also an utterance phrase: its words (the key split on '_', e.g.
// "bring_resin" -> "bring", "resin") must occur in an utterance in that order, each on word
// boundaries and without regard to case, with only filler words ("the", "a", "me",
// "please", ... kFillerWords) between them: "Bring me the resin, please" names bring_resin.
// The reactive branch's last leaf, reactive:action_mapping, takes the first utterance of
// the cycle that no rule consumed and that names a phrase (the phrase with the most words
// wins, then the mapping's order), and runs its skill through the gates as a request of
// the person (human priority is not checked).
//
// Interruption. A skill run publishes who started it (extensions.skills.<id>.started_by,
// the decision's source). A reactive leaf of rank r (rule index; the action_mapping leaf
// after every rule) may interrupt the running skill when robot.status == busy, the running
// skill is `interruptible` (robot_skills.json, default true), it is not the leaf's own
// skill, and it was started by something of lower priority: the dispatch branch, the
// fallback (model, planner), or a reactive leaf of rank > r. A run an operator started
// ("operator") is never interrupted by the engine. Then the leaf's skill is checked with
// every gate but robot-idle, and its decision names the run it interrupts ("interrupts");
// the runtime cancels that run through the executor's cancel and starts the new one. A
// non-interruptible skill finishes first; only safety (an ABORT) stops it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "auraplug/hybrid_bt/snapshot_view.hpp"
#include "aura/task/task.hpp"

namespace aura::hybrid_bt {

struct CompiledTree;

// The label (trace and decision source) of the action_mapping leaf.
inline constexpr std::string_view kActionMappingLabel = "reactive:action_mapping";

struct MappedPhrase {
  std::string key;                 // the action_mapping key ("bring_resin")
  std::vector<std::string> words;  // lower case ("bring", "resin")
  std::size_t skill = 0;           // index into CompiledTree::skills
};

// Words that may stand between a phrase's words.
inline constexpr std::string_view kFillerWords[] = {"the", "a", "an", "me", "us", "my", "our", "some", "please", "that", "this"};

// The phrases of `tree`'s action_mapping (skills already compiled), in mapping order.
std::vector<MappedPhrase> compile_phrases(const CompiledTree& tree);
// `words` occur in `text` as described above.
bool names_phrase(std::string_view text, const std::vector<std::string>& words);

struct Interruption {
  const task::Skill* running = nullptr;  // the running skill, if the snapshot shows one
  std::string_view started_by;           // its extensions.skills.<id>.started_by ("" unknown)
  bool allowed = false;                  // the leaf may interrupt it
  std::string why_not;                   // !allowed and running: why ("not interruptible", ...)
};

// Whether a reactive leaf of `rank` running `skill` may interrupt the running skill now.
Interruption check_interruption(const CompiledTree& tree, const SnapshotView& view, std::size_t rank,
                                const task::Skill& skill);

}  // namespace aura::hybrid_bt
