#include "spans.hpp"

#include <algorithm>
#include <queue>
#include <string_view>
#include <tuple>
#include <unordered_map>

namespace aura::eval::detail {

std::string action_key(const Event& event) {
  if (!has_parameters(event)) return event.skill;
  std::string key = event.skill;
  key += '\0';  // not in a skill id, so no parameterless skill shares the key
  key += event.parameters.dump();
  return key;
}

SkillTable SkillTable::of(const Track& a, const Track& b) {
  // A hash map only to find the distinct actions; the table itself is sorted.
  std::unordered_map<std::string, const Event*> seen;
  for (const Track* track : {&a, &b})
    for (const auto& event : track->events) seen.emplace(action_key(event), &event);
  SkillTable table;
  for (const auto& [key, event] : seen) table.keys.push_back(key);
  std::sort(table.keys.begin(), table.keys.end());
  table.actions.reserve(table.keys.size());
  for (const auto& key : table.keys) {
    const Event* event = seen.at(key);
    table.actions.push_back({event->skill, 0.0, 0.0, has_parameters(*event) ? event->parameters : nullptr});
  }
  return table;
}

int SkillTable::id(const Event& event) const {
  const std::string key = action_key(event);
  const auto it = std::lower_bound(keys.begin(), keys.end(), key);
  return it != keys.end() && *it == key ? static_cast<int>(it - keys.begin()) : -1;
}

std::vector<Span> spans_of(const Track& track, const SkillTable& table) {
  // One hash lookup per event; the map is only a cache of table.id().
  std::unordered_map<std::string_view, int> ids;
  ids.reserve(table.keys.size());
  for (std::size_t i = 0; i < table.keys.size(); ++i) ids.emplace(table.keys[i], static_cast<int>(i));
  std::vector<Span> out;
  out.reserve(track.events.size());
  for (const auto& event : track.events) {
    const auto it = ids.find(action_key(event));
    out.push_back({it == ids.end() ? -1 : it->second, event.start, event.end});
  }
  return out;
}

std::vector<Span> normalized_spans(const Track& predictions, double horizon, const SkillTable& table) {
  std::vector<Span> clipped;
  clipped.reserve(predictions.events.size());
  for (const auto& span : spans_of(predictions, table)) {
    const double start = std::max(0.0, span.start);
    const double end = std::min(horizon, span.end);
    if (end > start) clipped.push_back({span.skill, start, end});
  }
  std::sort(clipped.begin(), clipped.end(), [](const Span& a, const Span& b) {
    return std::tie(a.start, a.skill, a.end) < std::tie(b.start, b.skill, b.end);
  });
  // In start order, each span either extends the open merged span of its skill or opens a
  // new one. A merged span keeps its first member's (start, skill), which is unique after
  // merging, so the output stays ordered by (start, skill, end).
  std::vector<Span> merged;
  merged.reserve(clipped.size());
  std::vector<std::ptrdiff_t> open(table.keys.size(), -1);
  for (const auto& span : clipped) {
    auto& index = open[static_cast<std::size_t>(span.skill)];
    if (index >= 0 && span.start <= merged[static_cast<std::size_t>(index)].end) {
      auto& target = merged[static_cast<std::size_t>(index)];
      target.end = std::max(target.end, span.end);
    } else {
      index = static_cast<std::ptrdiff_t>(merged.size());
      merged.push_back(span);
    }
  }
  return merged;
}

std::vector<Span> label_spans(const std::vector<Span>& spans, double horizon) {
  std::vector<std::size_t> order;
  std::vector<double> times = {0.0, horizon};
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const double start = std::max(0.0, spans[i].start);
    const double end = std::min(horizon, spans[i].end);
    if (end <= start) continue;
    order.push_back(i);
    times.push_back(start);
    times.push_back(end);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::tie(spans[a].start, a) < std::tie(spans[b].start, b);
  });
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  // Max-heap on (start, index) of the spans begun so far; expired ones are dropped lazily
  // when they reach the top.
  std::priority_queue<std::pair<double, std::size_t>> active;
  std::vector<Span> out;
  std::size_t next = 0;
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    const double t = times[k];
    if (t >= horizon) break;
    for (; next < order.size() && std::max(0.0, spans[order[next]].start) <= t; ++next)
      active.emplace(spans[order[next]].start, order[next]);
    while (!active.empty() && std::min(horizon, spans[active.top().second].end) <= t) active.pop();
    const int label = active.empty() ? kWait : spans[active.top().second].skill;
    if (!out.empty() && out.back().skill == label)
      out.back().end = times[k + 1];
    else
      out.push_back({label, t, times[k + 1]});
  }
  return out;
}

}  // namespace aura::eval::detail
