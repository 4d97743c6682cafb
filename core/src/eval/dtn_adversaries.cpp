// The alternative-schedule adversaries (adversaries.hpp): the suite that shows a ground truth
// with a disjunction accepts either plan and penalises an inconsistent mix of the two.
#include <cmath>
#include <limits>

#include <spdlog/fmt/fmt.h>

#include "aura/eval/adversaries.hpp"
#include "aura/eval/alternatives.hpp"

namespace aura::eval {

namespace {

constexpr double kNoPaperScore = std::numeric_limits<double>::quiet_NaN();

// Event 2 of adversary_ground_truth() and its second plan: put the roller down at the mold,
// then steady the mold while the person rolls.
const Event kHandOver{"hand_over_roller", 29.0, 44.0};
const Event kPlaceRoller{"place_roller_at_mold", 29.0, 35.0};
const Event kSteadyMold{"steady_mold", 37.0, 44.0};

// adversary_ground_truth() with event 2 replaced by `middle` (in its place).
Track with_second(const std::vector<Event>& middle) {
  Track gt = adversary_ground_truth();
  Track out{gt.duration, {gt.events.front()}};
  for (const auto& e : middle) out.events.push_back(e);
  for (std::size_t i = 2; i < gt.events.size(); ++i) out.events.push_back(gt.events[i]);
  return out;
}

}  // namespace

Track dtn_adversary_ground_truth() {
  Track gt = adversary_ground_truth();
  gt.events.erase(gt.events.begin() + 1);
  Alternative first{{kHandOver}, false};
  Alternative second{{kPlaceRoller, kSteadyMold}, true};
  gt.disjunctions.push_back(Disjunction{1, {first, second}});
  return gt;
}

std::vector<Adversary> dtn_adversary_suite() {
  const Track plain = adversary_ground_truth();
  std::vector<Adversary> suite;
  suite.push_back({"first_alternative", "Follows the first plan exactly (the oracle of the plain suite).", kNoPaperScore,
                   plain});
  suite.push_back({"second_alternative", "Follows the second, two-phase plan exactly.", kNoPaperScore,
                   with_second({kPlaceRoller, kSteadyMold})});
  suite.push_back({"mixed_alternatives",
                   "Starts the second plan (roller at the mold), then hands the roller over in its second phase's slot.",
                   kNoPaperScore, with_second({kPlaceRoller, {kHandOver.skill, kSteadyMold.start, kSteadyMold.end}})});
  Track both = plain;
  both.events.push_back(kPlaceRoller);
  both.events.push_back(kSteadyMold);
  suite.push_back({"both_alternatives", "Does both plans: the first, plus the second's two phases.", kNoPaperScore, both});
  suite.push_back({"second_unfinished", "Only the first phase of the second plan.", kNoPaperScore,
                   with_second({kPlaceRoller})});
  suite.push_back({"silent", "Empty prediction track.", kNoPaperScore, Track{plain.duration, {}}});
  return suite;
}

std::vector<AdversaryScore> score_dtn_adversaries(const AScoreParams& params) {
  const Track gt = dtn_adversary_ground_truth();
  std::vector<AdversaryScore> scores;
  for (auto& adversary : dtn_adversary_suite()) {
    AScoreResult ascore = compute_ascore(gt, adversary.predictions, params);
    Baselines baselines = compute_baselines(chosen_schedule(gt, ascore), adversary.predictions);
    scores.push_back({std::move(adversary), std::move(ascore), std::move(baselines)});
  }
  return scores;
}

std::string format_dtn_adversary_table(const std::vector<AdversaryScore>& scores) {
  std::string out =
      "| Adversary | Schedule | F1 | mIoU | P_agree | Task | q_wait | Wait | A-Score |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : scores) {
    const std::size_t choice = s.ascore.alternatives.empty() ? 0 : s.ascore.alternatives.front();
    out += fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | **{:.3f}** |\n",
                       s.adversary.name, choice == 0 ? "first" : "second", s.baselines.event_f1, s.baselines.miou,
                       s.baselines.p_agree, s.ascore.task_term, s.ascore.q_wait, s.ascore.wait_term, s.ascore.a_score);
  }
  return out;
}

}  // namespace aura::eval
