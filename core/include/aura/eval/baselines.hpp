// aura/eval/baselines.hpp -- the metrics the A-Score is compared against (paper §5.1) and
// the standard segmental metrics (MS-TCN conventions).
//
// Event-F1: a GT event and a prediction may match when their starts differ by at most the
// tolerance (15 s), whatever their skills. Matching is one-to-one and greedy on the
// smallest start difference over all candidate pairs (ties: earlier GT event, then earlier
// prediction). mIoU and mAcc are the mean IoU and the fraction of equal skills over the
// matched pairs (0 when nothing matched). P_agree is the fraction of [0, T] at which the
// active predicted skill equals the active GT skill, or both are WAIT.
// Segmental metrics work on the label timelines: at each instant the active label is the
// skill of the covering interval that started last (WAIT when none); a segment is a
// maximal run of one label. WAIT is the background. F1@k: each predicted segment, in time
// order, is a hit if its best-IoU same-label GT segment reaches IoU >= k/100 and is not yet
// hit; otherwise a false positive; unhit GT segments are false negatives. Edit score:
// 1 - Levenshtein(pred labels, GT labels) / max(lengths), 1 when both are empty.
// All values are in [0, 1]. Predictions are normalized as for the A-Score.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "aura/eval/track.hpp"

namespace aura::eval {

inline constexpr double kEventStartTolerance = 15.0;
inline constexpr std::array<int, 3> kSegmentalThresholds = {10, 25, 50};
inline const std::string kWaitLabel = "WAIT";

struct MatchCounts {
  int tp = 0;
  int fp = 0;
  int fn = 0;
  // 2tp / (2tp + fp + fn); 1 when there was nothing to find and nothing was predicted.
  double f1() const;
};

struct Baselines {
  MatchCounts event;          // event-level matching (start tolerance)
  double event_f1 = 0.0;
  double miou = 0.0;
  double macc = 0.0;
  double p_agree = 0.0;
  std::array<MatchCounts, 3> segmental{};  // per kSegmentalThresholds
  std::array<double, 3> f1_at{};           // F1@10, F1@25, F1@50
  double edit = 0.0;
};

struct Segment {
  std::string label;
  double start = 0.0;
  double end = 0.0;
};

// The label timeline of a track over [0, horizon] (covers it, WAIT included, adjacent
// equal labels merged).
std::vector<Segment> label_timeline(const Track& track, double horizon);

Baselines compute_baselines(const Track& ground_truth, const Track& predictions,
                            double start_tolerance = kEventStartTolerance);

}  // namespace aura::eval
