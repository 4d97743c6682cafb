#include "aura/eval/baselines.hpp"
#include "aura/eval/alternatives.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "spans.hpp"

namespace aura::eval {

using detail::kWait;
using detail::Span;

double MatchCounts::f1() const {
  const int denominator = 2 * tp + fp + fn;
  return denominator == 0 ? 1.0 : 2.0 * tp / denominator;
}

std::vector<Segment> label_timeline(const Track& track, double horizon) {
  const auto table = detail::SkillTable::of(track, Track{});
  std::vector<Segment> out;
  for (const auto& span : detail::label_spans(detail::spans_of(track, table), horizon))
    out.push_back({span.skill == kWait ? kWaitLabel : action_label(table.actions[static_cast<std::size_t>(span.skill)]),
                   span.start, span.end});
  return out;
}

namespace {

double iou(double s1, double e1, double s2, double e2) {
  const double inter = std::max(0.0, std::min(e1, e2) - std::max(s1, s2));
  const double uni = std::max(e1, e2) - std::min(s1, s2);
  return uni > 0.0 ? inter / uni : 0.0;
}

// pred is sorted by start.
void event_matching(const std::vector<Span>& gt, const std::vector<Span>& pred, double tolerance, Baselines& out) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const double s = gt[i].start;
    auto it = std::lower_bound(pred.begin(), pred.end(), s - tolerance,
                               [](const Span& e, double v) { return e.start < v; });
    for (; it != pred.end() && it->start <= s + tolerance; ++it)
      pairs.emplace_back(std::abs(it->start - s), i, static_cast<std::size_t>(it - pred.begin()));
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> gt_used(gt.size(), false);
  std::vector<bool> pred_used(pred.size(), false);
  double iou_sum = 0.0;
  int same_skill = 0;
  for (const auto& [distance, i, j] : pairs) {
    if (gt_used[i] || pred_used[j]) continue;
    gt_used[i] = pred_used[j] = true;
    ++out.event.tp;
    iou_sum += iou(gt[i].start, gt[i].end, pred[j].start, pred[j].end);
    if (gt[i].skill == pred[j].skill) ++same_skill;
  }
  out.event.fp = static_cast<int>(pred.size()) - out.event.tp;
  out.event.fn = static_cast<int>(gt.size()) - out.event.tp;
  out.event_f1 = out.event.f1();
  out.miou = out.event.tp > 0 ? iou_sum / out.event.tp : 0.0;
  out.macc = out.event.tp > 0 ? static_cast<double>(same_skill) / out.event.tp : 0.0;
}

double agreement(const std::vector<Span>& gt, const std::vector<Span>& pred, double horizon) {
  double agree = 0.0;
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < gt.size() && j < pred.size()) {
    const double start = std::max(gt[i].start, pred[j].start);
    const double end = std::min(gt[i].end, pred[j].end);
    if (end > start && gt[i].skill == pred[j].skill) agree += end - start;
    if (gt[i].end < pred[j].end)
      ++i;
    else
      ++j;
  }
  return horizon > 0.0 ? agree / horizon : 0.0;
}

std::vector<Span> foreground(const std::vector<Span>& segments) {
  std::vector<Span> out;
  for (const auto& s : segments)
    if (s.skill != kWait) out.push_back(s);
  return out;
}

MatchCounts segmental_f1(const std::vector<Span>& gt, const std::vector<Span>& pred, double threshold) {
  MatchCounts counts;
  std::vector<bool> hit(gt.size(), false);
  for (const auto& p : pred) {
    double best = 0.0;
    std::size_t best_index = gt.size();
    // GT segments are disjoint and sorted: only those overlapping p can have IoU > 0.
    auto it = std::lower_bound(gt.begin(), gt.end(), p.start, [](const Span& g, double v) { return g.end <= v; });
    for (; it != gt.end() && it->start < p.end; ++it) {
      if (it->skill != p.skill) continue;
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

double edit_score(const std::vector<Span>& gt, const std::vector<Span>& pred) {
  const std::size_t n = pred.size();
  const std::size_t m = gt.size();
  if (n == 0 && m == 0) return 1.0;
  std::vector<std::size_t> previous(m + 1);
  std::vector<std::size_t> current(m + 1);
  for (std::size_t j = 0; j <= m; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    current[0] = i;
    const int label = pred[i - 1].skill;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t substitute = previous[j - 1] + (label == gt[j - 1].skill ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitute});
    }
    std::swap(previous, current);
  }
  return 1.0 - static_cast<double>(previous[m]) / static_cast<double>(std::max(n, m));
}

}  // namespace

Baselines compute_baselines(const Track& ground_truth, const Track& predictions, double start_tolerance) {
  if (!ground_truth.disjunctions.empty())  // the schedule the default A-Score picks (alternatives.hpp)
    return compute_baselines(best_schedule(ground_truth, predictions).ground_truth, predictions, start_tolerance);
  const double horizon = ground_truth.duration;
  const auto table = detail::SkillTable::of(ground_truth, predictions);
  const std::vector<Span> gt = detail::spans_of(ground_truth, table);
  const std::vector<Span> pred = detail::normalized_spans(predictions, horizon, table);
  Baselines out;
  event_matching(gt, pred, start_tolerance, out);
  const auto gt_timeline = detail::label_spans(gt, horizon);
  const auto pred_timeline = detail::label_spans(pred, horizon);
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
