#include "aura/eval/ascore.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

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

struct Interval {
  double start;
  double end;
};

// Same-skill predictions of a normalized track: disjoint and sorted by start (and end).
using BySkill = std::map<std::string, std::vector<Interval>, std::less<>>;

BySkill group_by_skill(const Track& normalized) {
  BySkill groups;
  for (const auto& event : normalized.events) groups[event.skill].push_back({event.start, event.end});
  return groups;
}

// Best (smallest) exponent (ds/sigma)^2 + (de/sigma)^2 over the candidates; scanning
// outward from the nearest start stops once (ds/sigma)^2 alone cannot beat the best.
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

// Union of the GT intervals of each skill, merged and sorted.
BySkill gt_unions(const Track& gt) {
  BySkill unions;
  for (const auto& event : gt.events) unions[event.skill].push_back({event.start, event.end});
  for (auto& [skill, intervals] : unions) {
    std::sort(intervals.begin(), intervals.end(),
              [](const Interval& a, const Interval& b) { return a.start < b.start || (a.start == b.start && a.end < b.end); });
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

// Sum over predictions of |I_j| - |I_j n Phi_a|, both lists sorted and disjoint.
double pollution(const std::vector<Interval>& predictions, const std::vector<Interval>* phi) {
  double total = 0.0;
  std::size_t k = 0;
  for (const auto& p : predictions) {
    double overlap = 0.0;
    if (phi != nullptr) {
      while (k < phi->size() && (*phi)[k].end <= p.start) ++k;
      for (std::size_t m = k; m < phi->size() && (*phi)[m].start < p.end; ++m)
        overlap += std::min(p.end, (*phi)[m].end) - std::max(p.start, (*phi)[m].start);
    }
    total += std::max(0.0, (p.end - p.start) - overlap);
  }
  return total;
}

}  // namespace

AScoreResult compute_ascore(const Track& ground_truth, const Track& predictions, const AScoreParams& params) {
  check_params(params);
  const double horizon = ground_truth.duration;
  const Track normalized = normalize_predictions(predictions, horizon);
  const BySkill predicted = group_by_skill(normalized);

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

  result.events.reserve(ground_truth.events.size());
  for (const auto& event : ground_truth.events) {
    EventQuality quality{event.skill, event.start, event.end, 0.0, std::nullopt};
    if (const auto it = predicted.find(event.skill); it != predicted.end()) {
      const auto [exponent, index] = best_match(it->second, event.start, event.end, params.alpha * event.length());
      quality.q = std::exp(-exponent);
      quality.matched = Event{event.skill, it->second[index].start, it->second[index].end};
    }
    result.task_term += event.length() / result.z * quality.q;
    result.events.push_back(std::move(quality));
  }

  const BySkill unions = gt_unions(ground_truth);
  for (const auto& [skill, intervals] : predicted) {
    const auto it = unions.find(skill);
    result.t_fp += pollution(intervals, it == unions.end() ? nullptr : &it->second);
  }
  result.q_wait = result.t_wait == 0.0 ? 1.0 : std::exp(-result.t_fp / (params.beta * result.t_wait));
  result.wait_term = params.wait_weight * result.t_wait / result.z * result.q_wait;
  result.a_score = result.task_term + result.wait_term;
  return result;
}

}  // namespace aura::eval
