#include "aura/eval/ascore.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aura/eval/alternatives.hpp"
#include "spans.hpp"

namespace aura::eval {

void check_params(const AScoreParams& params) {
  if (!(std::isfinite(params.alpha) && params.alpha > 0.0))
    throw std::invalid_argument("alpha must be a finite number > 0, got " + format_seconds(params.alpha));
  if (!(std::isfinite(params.beta) && params.beta > 0.0))
    throw std::invalid_argument("beta must be a finite number > 0, got " + format_seconds(params.beta));
  if (!(std::isfinite(params.wait_weight) && params.wait_weight >= 0.0))
    throw std::invalid_argument("wait weight must be a finite number >= 0, got " +
                                format_seconds(params.wait_weight));
}

namespace {

using detail::Span;

struct Interval {
  double start;
  double end;
};

// Intervals per skill id.
using BySkill = std::vector<std::vector<Interval>>;

// Same-skill predictions of a normalized set come out disjoint and sorted by start.
BySkill group(const std::vector<Span>& spans, std::size_t skills) {
  BySkill groups(skills);
  for (const auto& span : spans) groups[static_cast<std::size_t>(span.skill)].push_back({span.start, span.end});
  return groups;
}

// Best (smallest) exponent (ds/sigma)^2 + (de/sigma)^2 over the candidates; scanning
// outward from the nearest start stops once (ds/sigma)^2 alone cannot beat the best.
// Equal exponents keep the earlier candidate.
std::pair<double, std::size_t> best_match(const std::vector<Interval>& candidates, double start, double end,
                                          double sigma) {
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_index = candidates.size();
  const auto consider = [&](std::size_t i) {
    const double ds = (candidates[i].start - start) / sigma;
    const double de = (candidates[i].end - end) / sigma;
    const double exponent = ds * ds + de * de;
    if (exponent < best || (exponent == best && i < best_index)) {
      best = exponent;
      best_index = i;
    }
    return ds * ds;
  };
  const auto pivot = static_cast<std::size_t>(
      std::lower_bound(candidates.begin(), candidates.end(), start,
                       [](const Interval& c, double s) { return c.start < s; }) -
      candidates.begin());
  for (std::size_t i = pivot; i < candidates.size(); ++i)
    if (consider(i) > best) break;
  for (std::size_t i = pivot; i-- > 0;)
    if (consider(i) > best) break;
  return {best, best_index};
}

// Phi_a: the union of the GT intervals of each skill, merged and sorted.
BySkill gt_unions(const std::vector<Span>& gt, std::size_t skills) {
  BySkill unions(skills);
  for (const auto& span : gt) unions[static_cast<std::size_t>(span.skill)].push_back({span.start, span.end});
  for (auto& intervals : unions) {
    std::sort(intervals.begin(), intervals.end(), [](const Interval& a, const Interval& b) {
      return a.start < b.start || (a.start == b.start && a.end < b.end);
    });
    std::vector<Interval> merged;
    for (const auto& interval : intervals) {
      if (!merged.empty() && interval.start <= merged.back().end)
        merged.back().end = std::max(merged.back().end, interval.end);
      else
        merged.push_back(interval);
    }
    intervals = std::move(merged);
  }
  return unions;
}

// Sum over predictions of |I_j| - |I_j n Phi|, both lists sorted and disjoint (an empty
// Phi makes every prediction pure pollution).
double pollution(const std::vector<Interval>& predictions, const std::vector<Interval>& phi) {
  double total = 0.0;
  std::size_t k = 0;
  for (const auto& p : predictions) {
    double overlap = 0.0;
    while (k < phi.size() && phi[k].end <= p.start) ++k;
    for (std::size_t m = k; m < phi.size() && phi[m].start < p.end; ++m)
      overlap += std::min(p.end, phi[m].end) - std::max(p.start, phi[m].start);
    total += std::max(0.0, (p.end - p.start) - overlap);
  }
  return total;
}

}  // namespace

AScoreResult compute_ascore(const Track& ground_truth, const Track& predictions, const AScoreParams& params) {
  check_params(params);
  if (!predictions.disjunctions.empty())
    throw std::invalid_argument("a prediction track has alternatives; only ground truth may have them");
  if (!ground_truth.disjunctions.empty()) return best_schedule(ground_truth, predictions, params).result;
  const double horizon = ground_truth.duration;
  const auto table = detail::SkillTable::of(ground_truth, predictions);
  const std::size_t skills = table.keys.size();
  const BySkill predicted = group(detail::normalized_spans(predictions, horizon, table), skills);
  const std::vector<Span> gt = detail::spans_of(ground_truth, table);

  AScoreResult result;
  double total_length = 0.0;
  for (const auto& event : ground_truth.events) total_length += event.length();
  result.t_wait = horizon - total_length;
  if (std::abs(result.t_wait) <= 1e-9 * horizon) result.t_wait = 0.0;
  if (result.t_wait < 0.0)
    throw std::invalid_argument("ground-truth events sum to " + format_seconds(total_length) +
                                " s, more than the duration " + format_seconds(horizon) + " s");
  result.z = total_length + params.wait_weight * result.t_wait;
  if (!(result.z > 0.0))
    throw std::invalid_argument("nothing to score: no ground-truth event time and a zero wait weight (Z = 0)");

  result.events.reserve(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const auto& event = ground_truth.events[i];
    EventQuality quality{event.skill, event.start, event.end, 0.0, std::nullopt, event.parameters};
    const auto& candidates = predicted[static_cast<std::size_t>(gt[i].skill)];
    if (!candidates.empty()) {
      const auto [exponent, index] = best_match(candidates, event.start, event.end, params.alpha * event.length());
      quality.q = std::exp(-exponent);
      quality.matched = Event{event.skill, candidates[index].start, candidates[index].end, event.parameters};
    }
    result.task_term += event.length() / result.z * quality.q;
    result.events.push_back(std::move(quality));
  }

  const BySkill unions = gt_unions(gt, skills);
  for (std::size_t skill = 0; skill < skills; ++skill) result.t_fp += pollution(predicted[skill], unions[skill]);
  result.q_wait = result.t_wait == 0.0 ? 1.0 : std::exp(-result.t_fp / (params.beta * result.t_wait));
  result.wait_term = params.wait_weight * result.t_wait / result.z * result.q_wait;
  result.a_score = result.task_term + result.wait_term;
  return result;
}

}  // namespace aura::eval
