// Internal to aura_eval: tracks with actions (skill id plus canonical parameters, see
// track.hpp) interned to small integers, so the scorers sort and compare numbers instead of
// strings. Ids follow the sorted order of the action keys, which keeps every result
// independent of hashing; a parameterless skill's key is its id, so tracks without
// parameters get the ids they always had.
#pragma once

#include <string>
#include <vector>

#include "aura/eval/track.hpp"

namespace aura::eval::detail {

struct Span {
  int skill;  // action id: index into SkillTable::keys; kWait (-1) in label timelines
  double start;
  double end;
};

inline constexpr int kWait = -1;

// "skill" without parameters, "skill\0{canonical parameters}" with them.
std::string action_key(const Event& event);

struct SkillTable {
  std::vector<std::string> keys;  // action keys, sorted, unique
  std::vector<Event> actions;     // per key: its skill and parameters (times unused)
  // Every action of both tracks.
  static SkillTable of(const Track& a, const Track& b);
  int id(const Event& event) const;  // -1 when absent
};

// The track's events in their order, actions as ids (every action must be in the table).
std::vector<Span> spans_of(const Track& track, const SkillTable& table);

// The prediction set P: clipped to [0, horizon], empty dropped, same-action overlapping or
// touching intervals merged; ordered by (start, action id, end).
std::vector<Span> normalized_spans(const Track& predictions, double horizon, const SkillTable& table);

// Label timeline over [0, horizon]: at each instant the span that started last (later in
// the list on equal starts) is active, kWait when none; adjacent equal labels merged.
std::vector<Span> label_spans(const std::vector<Span>& spans, double horizon);

}  // namespace aura::eval::detail
