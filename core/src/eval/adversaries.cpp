#include "aura/eval/adversaries.hpp"
#include "aura/eval/alternatives.hpp"

#include <algorithm>

namespace aura::eval {

namespace {
constexpr double kDuration = 100.0;

Track transform(const Track& gt, double shift_start, double shift_end) {
  Track out{gt.duration, {}};
  for (const auto& e : gt.events) out.events.push_back({e.skill, e.start + shift_start, e.end + shift_end});
  return out;
}
}  // namespace

Track adversary_ground_truth() {
  // Lengths 16, 15, 12, 11, 11 s; gaps 10, 3, 7, 4, 5, 6 s (T_wait = 35 s).
  return Track{kDuration,
               {{"fetch_resin_bottle", 10.0, 26.0},
                {"hand_over_roller", 29.0, 44.0},
                {"hold_ply", 51.0, 63.0},
                {"consolidate_layer", 67.0, 78.0},
                {"return_tools", 83.0, 94.0}}};
}

std::vector<Adversary> adversary_suite() {
  const Track gt = adversary_ground_truth();
  std::vector<Adversary> suite;
  suite.push_back({"oracle", "Copies GT exactly (sanity check).", 1.00, gt});
  suite.push_back({"silent", "Empty prediction track.", 0.24, Track{gt.duration, {}}});

  // The catalog is the GT skills in order of appearance; each event takes the next one.
  Track swapped = gt;
  for (std::size_t i = 0; i < swapped.events.size(); ++i)
    swapped.events[i].skill = gt.events[(i + 1) % gt.events.size()].skill;
  suite.push_back({"right_time_wrong_action", "GT intervals, each labelled with the next skill of the catalog.", 0.05,
                   swapped});

  suite.push_back({"near_miss", "GT shifted by +12 s.", 0.24, transform(gt, 12.0, 12.0)});
  suite.push_back({"far_shifted", "GT shifted by +30 s.", 0.08, transform(gt, 30.0, 30.0)});
  suite.push_back({"premature", "GT shifted by -15 s.", 0.14, transform(gt, -15.0, -15.0)});
  suite.push_back({"over_extender", "Correct starts; every end padded by +5 s.", 0.76, transform(gt, 0.0, 5.0)});

  Track middle{gt.duration, {}};
  for (const auto& e : gt.events)
    middle.events.push_back({e.skill, e.start + 0.375 * e.length(), e.end - 0.375 * e.length()});
  suite.push_back({"late_start_early_stop", "Right action, only the middle 25% of each GT event.", 0.81, middle});

  // Oracle plus a 5 s event centred in the longest WAIT gap (the first one on ties).
  double gap_start = 0.0;
  double gap_end = gt.events.front().start;
  for (std::size_t i = 0; i <= gt.events.size(); ++i) {
    const double s = i == 0 ? 0.0 : gt.events[i - 1].end;
    const double e = i == gt.events.size() ? gt.duration : gt.events[i].start;
    if (e - s > gap_end - gap_start) {
      gap_start = s;
      gap_end = e;
    }
  }
  Track blip = gt;
  const double centre = (gap_start + gap_end) / 2.0;
  blip.events.push_back({gt.events.front().skill, centre - 2.5, centre + 2.5});
  suite.push_back({"wait_blip", "Oracle plus one 5 s spurious event in the longest gap.", 0.97, blip});

  Track half{gt.duration, {}};
  for (std::size_t i = 0; i < gt.events.size(); i += 2) half.events.push_back(gt.events[i]);
  suite.push_back({"half_coverage", "Every other GT event copied perfectly, the rest dropped.", 0.70, half});
  return suite;
}

std::vector<AdversaryScore> score_adversaries(const AScoreParams& params) {
  const Track gt = adversary_ground_truth();
  std::vector<AdversaryScore> scores;
  for (auto& adversary : adversary_suite()) {
    AScoreResult ascore = compute_ascore(gt, adversary.predictions, params);
    Baselines baselines = compute_baselines(chosen_schedule(gt, ascore), adversary.predictions);
    scores.push_back({std::move(adversary), std::move(ascore), std::move(baselines)});
  }
  return scores;
}

}  // namespace aura::eval
