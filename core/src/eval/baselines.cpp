#include "aura/eval/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

namespace aura::eval {

double MatchCounts::f1() const {
  const int denominator = 2 * tp + fp + fn;
  return denominator == 0 ? 1.0 : 2.0 * tp / denominator;
}

std::vector<Segment> label_timeline(const Track& track, double horizon) {
  // Boundary sweep: at every instant the active label is the covering interval that
  // started last (later in the list on equal starts).
  struct Boundary {
    double t;
    bool is_start;
    std::size_t index;
  };
  std::vector<Boundary> boundaries;
  boundaries.reserve(track.events.size() * 2);
  for (std::size_t i = 0; i < track.events.size(); ++i) {
    const double start = std::max(0.0, track.events[i].start);
    const double end = std::min(horizon, track.events[i].end);
    if (end <= start) continue;
    boundaries.push_back({start, true, i});
    boundaries.push_back({end, false, i});
  }
  std::sort(boundaries.begin(), boundaries.end(), [](const Boundary& a, const Boundary& b) {
    return std::tie(a.t, a.is_start, a.index) < std::tie(b.t, b.is_start, b.index);
  });
  std::set<std::pair<double, std::size_t>> active;  // (start, index)
  std::vector<Segment> segments;
  const auto append = [&](const std::string& label, double start, double end) {
    if (end <= start) return;
    if (!segments.empty() && segments.back().label == label && segments.back().end == start)
      segments.back().end = end;
    else
      segments.push_back({label, start, end});
  };
  double cursor = 0.0;
  std::size_t b = 0;
  while (b < boundaries.size()) {
    const double t = boundaries[b].t;
    append(active.empty() ? kWaitLabel : track.events[active.rbegin()->second].skill, cursor, t);
    cursor = t;
    for (; b < boundaries.size() && boundaries[b].t == t; ++b) {
      const auto& boundary = boundaries[b];
      const std::pair<double, std::size_t> key{std::max(0.0, track.events[boundary.index].start), boundary.index};
      if (boundary.is_start)
        active.insert(key);
      else
        active.erase(key);
    }
  }
  append(kWaitLabel, cursor, horizon);
  return segments;
}

namespace {

double iou(double s1, double e1, double s2, double e2) {
  const double inter = std::max(0.0, std::min(e1, e2) - std::max(s1, s2));
  const double uni = std::max(e1, e2) - std::min(s1, s2);
  return uni > 0.0 ? inter / uni : 0.0;
}

void event_matching(const Track& gt, const Track& pred, double tolerance, Baselines& out) {
  // Candidate pairs within the start tolerance; pred is sorted by start.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < gt.events.size(); ++i) {
    const double s = gt.events[i].start;
    auto it = std::lower_bound(pred.events.begin(), pred.events.end(), s - tolerance,
                               [](const Event& e, double v) { return e.start < v; });
    for (; it != pred.events.end() && it->start <= s + tolerance; ++it)
      pairs.emplace_back(std::abs(it->start - s), i, static_cast<std::size_t>(it - pred.events.begin()));
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> gt_used(gt.events.size(), false);
  std::vector<bool> pred_used(pred.events.size(), false);
  double iou_sum = 0.0;
  int same_skill = 0;
  for (const auto& [distance, i, j] : pairs) {
    if (gt_used[i] || pred_used[j]) continue;
    gt_used[i] = pred_used[j] = true;
    ++out.event.tp;
    const auto& g = gt.events[i];
    const auto& p = pred.events[j];
    iou_sum += iou(g.start, g.end, p.start, p.end);
    if (g.skill == p.skill) ++same_skill;
  }
  out.event.fp = static_cast<int>(pred.events.size()) - out.event.tp;
  out.event.fn = static_cast<int>(gt.events.size()) - out.event.tp;
  out.event_f1 = out.event.f1();
  out.miou = out.event.tp > 0 ? iou_sum / out.event.tp : 0.0;
  out.macc = out.event.tp > 0 ? static_cast<double>(same_skill) / out.event.tp : 0.0;
}

double agreement(const std::vector<Segment>& gt, const std::vector<Segment>& pred, double horizon) {
  double agree = 0.0;
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < gt.size() && j < pred.size()) {
    const double start = std::max(gt[i].start, pred[j].start);
    const double end = std::min(gt[i].end, pred[j].end);
    if (end > start && gt[i].label == pred[j].label) agree += end - start;
    if (gt[i].end < pred[j].end)
      ++i;
    else
      ++j;
  }
  return horizon > 0.0 ? agree / horizon : 0.0;
}

std::vector<Segment> foreground(const std::vector<Segment>& segments) {
  std::vector<Segment> out;
  for (const auto& s : segments)
    if (s.label != kWaitLabel) out.push_back(s);
  return out;
}

MatchCounts segmental_f1(const std::vector<Segment>& gt, const std::vector<Segment>& pred, double threshold) {
  MatchCounts counts;
  std::vector<bool> hit(gt.size(), false);
  for (const auto& p : pred) {
    double best = 0.0;
    std::size_t best_index = gt.size();
    // GT segments are disjoint and sorted: only those overlapping p can have IoU > 0.
    auto it = std::lower_bound(gt.begin(), gt.end(), p.start, [](const Segment& g, double v) { return g.end <= v; });
    for (; it != gt.end() && it->start < p.end; ++it) {
      if (it->label != p.label) continue;
      const double value = iou(p.start, p.end, it->start, it->end);
      if (value > best) {
        best = value;
        best_index = static_cast<std::size_t>(it - gt.begin());
      }
    }
    if (best_index < gt.size() && best >= threshold && !hit[best_index]) {
      ++counts.tp;
      hit[best_index] = true;
    } else {
      ++counts.fp;
    }
  }
  counts.fn = static_cast<int>(gt.size()) - counts.tp;
  return counts;
}

double edit_score(const std::vector<Segment>& gt, const std::vector<Segment>& pred) {
  const std::size_t n = pred.size();
  const std::size_t m = gt.size();
  if (n == 0 && m == 0) return 1.0;
  std::vector<std::size_t> previous(m + 1);
  std::vector<std::size_t> current(m + 1);
  for (std::size_t j = 0; j <= m; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t substitute = previous[j - 1] + (pred[i - 1].label == gt[j - 1].label ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitute});
    }
    std::swap(previous, current);
  }
  return 1.0 - static_cast<double>(previous[m]) / static_cast<double>(std::max(n, m));
}

}  // namespace

Baselines compute_baselines(const Track& ground_truth, const Track& predictions, double start_tolerance) {
  const double horizon = ground_truth.duration;
  const Track pred = normalize_predictions(predictions, horizon);
  Baselines out;
  event_matching(ground_truth, pred, start_tolerance, out);
  const auto gt_timeline = label_timeline(ground_truth, horizon);
  const auto pred_timeline = label_timeline(pred, horizon);
  out.p_agree = agreement(gt_timeline, pred_timeline, horizon);
  const auto gt_segments = foreground(gt_timeline);
  const auto pred_segments = foreground(pred_timeline);
  for (std::size_t k = 0; k < kSegmentalThresholds.size(); ++k) {
    out.segmental[k] = segmental_f1(gt_segments, pred_segments, kSegmentalThresholds[k] / 100.0);
    out.f1_at[k] = out.segmental[k].f1();
  }
  out.edit = edit_score(gt_segments, pred_segments);
  return out;
}

}  // namespace aura::eval
