// Internal to aura_eval: tracks with skills interned to small integers, so the scorers sort
// and compare numbers instead of strings. Ids follow the sorted order of the skill names,
// which keeps every result independent of hashing.
#pragma once

#include <string>
#include <vector>

#include "aura/eval/track.hpp"

namespace aura::eval::detail {

struct Span {
  int skill;  // index into SkillTable::names; kWait (-1) in label timelines
  double start;
  double end;
};

inline constexpr int kWait = -1;

struct SkillTable {
  std::vector<std::string> names;  // sorted, unique
  // Every skill of both tracks.
  static SkillTable of(const Track& a, const Track& b);
  int id(const std::string& name) const;  // -1 when absent
};

// The track's events in their order, skills as ids (every skill must be in the table).
std::vector<Span> spans_of(const Track& track, const SkillTable& table);

// The prediction set P: clipped to [0, horizon], empty dropped, same-skill overlapping or
// touching intervals merged; ordered by (start, skill, end).
std::vector<Span> normalized_spans(const Track& predictions, double horizon, const SkillTable& table);

// Label timeline over [0, horizon]: at each instant the span that started last (later in
// the list on equal starts) is active, kWait when none; adjacent equal labels merged.
std::vector<Span> label_spans(const std::vector<Span>& spans, double horizon);

}  // namespace aura::eval::detail
