// aura/eval/adversaries.hpp -- the synthetic adversary suite of paper §5.1 / Table 2.
//
// The paper does not give its ground-truth layout; ours (docs/evaluation.md) is a 100 s
// track with five distinct skills, lengths 16, 15, 12, 11, 11 s (sum 65) and WAIT gaps
// 10, 3, 7, 4, 5, 6 s (sum T_wait = 35). Each adversary is a prediction track derived from
// it; shifted predictions are clipped to [0, T] by the scorer.
#pragma once

#include <string>
#include <vector>

#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"
#include "aura/eval/track.hpp"

namespace aura::eval {

struct Adversary {
  std::string name;         // oracle, silent, right_time_wrong_action, ...
  std::string description;
  double paper_a_score;     // Table 2's A-Score column
  Track predictions;
};

Track adversary_ground_truth();
std::vector<Adversary> adversary_suite();  // the ten, in Table 2 order

struct AdversaryScore {
  Adversary adversary;
  AScoreResult ascore;
  Baselines baselines;
};

std::vector<AdversaryScore> score_adversaries(const AScoreParams& params = {});

}  // namespace aura::eval
