// aura/eval/alternatives.hpp -- ground truth with alternative schedules (paper §6: a
// disjunctive temporal network in place of single intervals).
//
// A ground-truth Track may hold Disjunctions (track.hpp): interventions that any one of
// several alternatives satisfies, each alternative one or more phases with their own skill
// and interval. A *schedule* picks one alternative per disjunction; resolved, it is a plain
// track (the plain events and the chosen phases in document order). A prediction is scored
// against the schedule whose plain A-Score is highest (ties: the earliest choice in
// lexicographic order, first disjunction first), so choices are consistent across the whole
// track: T_wait, Z and the pollution's Phi all come from the chosen schedule, and a phase of
// an unchosen alternative pollutes like any unexpected action. compute_ascore does this by
// itself when the ground truth has disjunctions (AScoreResult::alternatives says which were
// chosen); a plain track has one schedule and scores exactly as before. The search is
// exhaustive, so loaders refuse ground truth with more than kMaxSchedules schedules.
#pragma once

#include <cstddef>
#include <vector>

#include "aura/eval/ascore.hpp"
#include "aura/eval/track.hpp"

namespace aura::eval {

inline constexpr std::size_t kMaxSchedules = 65536;

// The number of schedules (the product of the alternatives' counts), saturating at
// kMaxSchedules + 1.
std::size_t schedule_count(const Track& ground_truth);

// The plain track of one schedule; `choice[k]` indexes disjunction k's alternatives.
// Throws std::invalid_argument when `choice` does not fit the track.
Track resolve_schedule(const Track& ground_truth, const std::vector<std::size_t>& choice);

struct BestSchedule {
  std::vector<std::size_t> choice;  // per disjunction
  Track ground_truth;               // resolve_schedule(ground_truth, choice)
  AScoreResult result;              // its A-Score (result.alternatives == choice)
};

// Every schedule scored; the best as described above. Throws like compute_ascore.
BestSchedule best_schedule(const Track& ground_truth, const Track& predictions, const AScoreParams& params = {});

// The schedule the baselines compare against: the one the A-Score chose (`result` from
// compute_ascore on the same tracks); `ground_truth` itself when it has no alternatives.
Track chosen_schedule(const Track& ground_truth, const AScoreResult& result);

}  // namespace aura::eval
