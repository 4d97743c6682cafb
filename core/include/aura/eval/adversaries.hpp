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

// The alternative-schedule suite (paper §6, docs/evaluation.md): adversary_ground_truth()
// with event 2 (hand_over_roller, 29-44 s) given a second, two-phase alternative
// (place_roller_at_mold 29-35 s, then steady_mold 37-44 s). Its adversaries follow either
// plan, mix them, do both or only part of one; paper_a_score is NaN (the paper has none).
Track dtn_adversary_ground_truth();
std::vector<Adversary> dtn_adversary_suite();
std::vector<AdversaryScore> score_dtn_adversaries(const AScoreParams& params = {});
// | Adversary | Schedule | F1 | mIoU | P_agree | Task | q_wait | Wait | A-Score | (markdown)
std::string format_dtn_adversary_table(const std::vector<AdversaryScore>& scores);

}  // namespace aura::eval
