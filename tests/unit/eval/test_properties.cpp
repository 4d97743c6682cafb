// Property tests over thousands of random tracks: bounds, invariance under renaming the
// skills, and agreement with a direct, unoptimised transcription of Eq. 3-6.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"

using namespace aura::eval;

namespace {

Track random_track(std::mt19937& rng, double duration, int max_events, int skills, double max_length) {
  std::uniform_int_distribution<int> count(0, max_events);
  std::uniform_int_distribution<int> skill(0, skills - 1);
  std::uniform_real_distribution<double> start(0.0, duration);
  std::uniform_real_distribution<double> length(0.01, max_length);
  Track track{duration, {}};
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    const double s = start(rng);
    const double e = std::min(duration, s + length(rng));
    if (e > s) track.events.push_back({"skill" + std::to_string(skill(rng)), s, e});
  }
  return track;
}

// Ground truth whose events sum to at most T (so T_wait >= 0).
Track random_ground_truth(std::mt19937& rng, double duration) {
  Track gt = random_track(rng, duration, 8, 4, duration / 6.0);
  double total = 0.0;
  std::vector<Event> kept;
  for (const auto& e : gt.events)
    if (total + e.length() <= duration) {
      total += e.length();
      kept.push_back(e);
    }
  gt.events = kept;
  return gt;
}

// |[s,e] n union(intervals)| by sweeping the sorted boundaries.
double overlap_with_union(double s, double e, std::vector<std::pair<double, double>> intervals) {
  std::vector<double> cuts = {s, e};
  for (const auto& [a, b] : intervals) {
    cuts.push_back(std::clamp(a, s, e));
    cuts.push_back(std::clamp(b, s, e));
  }
  std::sort(cuts.begin(), cuts.end());
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double mid = (cuts[i] + cuts[i + 1]) / 2.0;
    const bool covered = std::any_of(intervals.begin(), intervals.end(),
                                     [&](const auto& iv) { return iv.first <= mid && mid < iv.second; });
    if (covered) total += cuts[i + 1] - cuts[i];
  }
  return total;
}

double reference_ascore(const Track& gt, const Track& raw, const AScoreParams& p) {
  const Track pred = normalize_predictions(raw, gt.duration);
  double sum_l = 0.0;
  for (const auto& g : gt.events) sum_l += g.length();
  double t_wait = gt.duration - sum_l;
  if (std::abs(t_wait) <= 1e-9 * gt.duration) t_wait = 0.0;
  const double z = sum_l + p.wait_weight * t_wait;
  double task = 0.0;
  for (const auto& g : gt.events) {
    double q = 0.0;
    const double sigma = p.alpha * g.length();
    for (const auto& j : pred.events)
      if (j.skill == g.skill)
        q = std::max(q, std::exp(-(std::pow((j.start - g.start) / sigma, 2) + std::pow((j.end - g.end) / sigma, 2))));
    task += g.length() / z * q;
  }
  double t_fp = 0.0;
  for (const auto& j : pred.events) {
    std::vector<std::pair<double, double>> phi;
    for (const auto& g : gt.events)
      if (g.skill == j.skill) phi.emplace_back(g.start, g.end);
    t_fp += j.length() - overlap_with_union(j.start, j.end, phi);
  }
  const double q_wait = t_wait == 0.0 ? 1.0 : std::exp(-t_fp / (p.beta * t_wait));
  return task + p.wait_weight * t_wait / z * q_wait;
}

Track renamed(const Track& track, const std::map<std::string, std::string>& names) {
  Track out = track;
  for (auto& e : out.events) e.skill = names.at(e.skill);
  return out;
}

}  // namespace

TEST_CASE("A-Score properties over random tracks") {
  std::mt19937 rng(20261214);
  // Renaming skill<k> to a different, order-scrambling set of names.
  const std::map<std::string, std::string> names = {
      {"skill0", "zeta"}, {"skill1", "alpha"}, {"skill2", "mu"}, {"skill3", "beta"}, {"skill4", "omega"}};
  std::uniform_real_distribution<double> param(0.2, 3.0);
  std::uniform_real_distribution<double> weight(0.0, 2.0);
  int checked = 0;
  for (int iteration = 0; iteration < 3000; ++iteration) {
    const double duration = iteration % 10 == 0 ? 20.0 : 120.0;
    const Track gt = random_ground_truth(rng, duration);
    const Track pred = random_track(rng, duration, 12, 5, 30.0);
    AScoreParams params{param(rng), param(rng), weight(rng)};
    if (gt.events.empty() && params.wait_weight == 0.0) continue;
    const AScoreResult r = compute_ascore(gt, pred, params);
    INFO("iteration " << iteration);
    CHECK(r.a_score >= 0.0);
    CHECK(r.a_score <= 1.0 + 1e-12);
    CHECK(r.q_wait <= 1.0);
    CHECK(r.a_score == Approx(reference_ascore(gt, pred, params)).margin(1e-12));
    const AScoreResult r2 = compute_ascore(renamed(gt, names), renamed(pred, names), params);
    CHECK(r2.a_score == Approx(r.a_score).margin(1e-12));
    CHECK(r2.t_fp == Approx(r.t_fp).margin(1e-9));
    const Baselines b = compute_baselines(gt, pred);
    const Baselines b2 = compute_baselines(renamed(gt, names), renamed(pred, names));
    CHECK(b2.p_agree == Approx(b.p_agree).margin(1e-12));
    for (const double v : {b.event_f1, b.miou, b.macc, b.p_agree, b.f1_at[0], b.f1_at[2], b.edit}) {
      CHECK(v >= 0.0);
      CHECK(v <= 1.0 + 1e-12);
    }
    ++checked;
  }
  CHECK(checked > 2500);
}

TEST_CASE("normalize_predictions is idempotent and yields disjoint same-skill intervals") {
  std::mt19937 rng(7);
  for (int iteration = 0; iteration < 500; ++iteration) {
    const Track raw = random_track(rng, 60.0, 20, 3, 15.0);
    const Track once = normalize_predictions(raw, 50.0);
    CHECK(normalize_predictions(once, 50.0) == once);
    std::map<std::string, double> last_end;
    for (const auto& e : once.events) {
      CHECK(e.start >= 0.0);
      CHECK(e.end <= 50.0);
      CHECK(e.end > e.start);
      if (last_end.contains(e.skill)) CHECK(e.start > last_end[e.skill]);
      last_end[e.skill] = e.end;
    }
  }
}
