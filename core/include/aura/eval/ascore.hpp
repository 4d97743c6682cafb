// aura/eval/ascore.hpp -- the Appropriateness Score of paper §3.1.3, Eq. 3-6.
//
//   L_i = e_i* - s_i*,  T_wait = T - sum L_i,  Z = sum L_i + w_w T_wait
//   q_i = max over predictions j with skill a_i* of exp(-((ds_j/s_i)^2 + (de_j/s_i)^2)),
//         s_i = alpha L_i, and q_i = 0 when no prediction has that skill
//   T_fp = sum_j (|I_j| - |I_j n Phi_{a_j}|), Phi_a = union of GT intervals of skill a
//   q_wait = exp(-T_fp / (beta T_wait)), 1 when T_wait = 0
//   A = sum (L_i/Z) q_i + w_w (T_wait/Z) q_wait
// "Skill" a_i here is the action: skill id plus parameters when the event has them
// (track.hpp), so a prediction with other arguments neither matches nor escapes T_fp.
// The predictions are normalized first (normalize_predictions: clipped to [0, T], same-action
// overlaps merged). Several GT events may claim the same prediction. The functions are pure
// and deterministic; invalid parameters or a ground truth with T_wait < 0 or Z = 0 throw
// std::invalid_argument. Ground truth with alternative schedules is scored against the best
// one (alternatives.hpp); predictions cannot have alternatives.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "aura/eval/track.hpp"

namespace aura::eval {

struct AScoreParams {
  double alpha = 1.0;        // timing scale: sigma_i = alpha * L_i   (> 0)
  double beta = 1.0;         // wait pollution scale                   (> 0)
  double wait_weight = 0.6;  // w_w, weight of the WAIT slice          (>= 0)
};

// Throws std::invalid_argument naming the bad parameter.
void check_params(const AScoreParams& params);

struct EventQuality {
  std::string skill;
  double start = 0.0;
  double end = 0.0;
  double q = 0.0;
  std::optional<Event> matched;  // the same-action prediction attaining q_i (earliest on ties)
  nlohmann::json parameters = nullptr;  // the GT event's, as in Event
};

struct AScoreResult {
  double a_score = 0.0;
  double task_term = 0.0;
  double wait_term = 0.0;
  double q_wait = 1.0;
  double t_fp = 0.0;
  double t_wait = 0.0;
  double z = 0.0;
  std::vector<EventQuality> events;  // one per GT event, in GT order (of the chosen schedule)
  // Ground truth with alternatives (alternatives.hpp): the alternative chosen per
  // disjunction, in their order. Empty for plain ground truth.
  std::vector<std::size_t> alternatives;
};

AScoreResult compute_ascore(const Track& ground_truth, const Track& predictions,
                            const AScoreParams& params = {});

}  // namespace aura::eval
