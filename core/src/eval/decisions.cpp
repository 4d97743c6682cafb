#include "aura/eval/decisions.hpp"

#include <array>
#include <stdexcept>

#include "aura/decision/decision.hpp"
#include "json_fields.hpp"

namespace aura::eval {

using decision::decision_type_from_string;

std::vector<DecisionTick> parse_decision_log(const std::string& text, const std::string& file) {
  std::vector<Diagnostic> out;
  std::vector<DecisionTick> ticks;
  double previous = -1.0;
  for_each_json_line(text, file, out, [&](int line, const nlohmann::json& object) {
    DecisionTick tick;
    bool ok = read_number(object, "t", file, "", tick.t, out, line);
    ok = read_string(object, "decision", file, "", tick.decision, out, line) && ok;
    if (ok && tick.t < 0.0) {
      out.push_back({file, "/t", line, 0, "found " + format_seconds(tick.t) + ", expected a time >= 0"});
      ok = false;
    }
    if (ok && tick.t < previous) {
      out.push_back({file, "/t", line, 0,
                     "t " + format_seconds(tick.t) + " is before the previous tick's " + format_seconds(previous) +
                         ", expected ticks in time order"});
      ok = false;
    }
    if (ok && !decision_type_from_string(tick.decision)) {
      out.push_back({file, "/decision", line, 0,
                     "found " + json_kind(object["decision"]) + ", expected one of " + decision::decision_type_names()});
      ok = false;
    }
    if (const auto it = object.find("action"); it != object.end() && !it->is_null()) {
      if (!it->is_string()) {
        out.push_back({file, "/action", line, 0, "found " + json_kind(*it) + ", expected a string or null"});
        ok = false;
      } else {
        tick.action = it->get<std::string>();
      }
    }
    if (const auto it = object.find("parameters"); it != object.end() && !it->is_null()) {
      if (!it->is_object()) {
        out.push_back({file, "/parameters", line, 0, "found " + json_kind(*it) + ", expected an object or null"});
        ok = false;
      } else if (!it->empty()) {
        tick.parameters = *it;
      }
    }
    if (!ok) return;
    previous = tick.t;
    ticks.push_back(std::move(tick));
  });
  if (!out.empty()) throw DiagnosticError(std::move(out));
  return ticks;
}

Track merge_ticks(const std::vector<DecisionTick>& ticks, double duration, const std::set<std::string>& counted_types) {
  std::array<bool, decision::kDecisionTypes.size()> counted{};
  for (const auto& name : counted_types) {
    const auto type = decision_type_from_string(name);
    if (!type)
      throw std::invalid_argument("unknown decision type \"" + name + "\", expected " +
                                  decision::decision_type_names(" or "));
    counted[static_cast<std::size_t>(*type)] = true;
  }
  Track track{duration, {}};
  const auto is_intervention = [&](const DecisionTick& tick) {
    const auto type = decision_type_from_string(tick.decision);
    return type && counted[static_cast<std::size_t>(*type)] && !tick.action.empty();
  };
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    if (ticks[i].t > duration)
      throw std::invalid_argument("tick " + std::to_string(i + 1) + " at t = " + format_seconds(ticks[i].t) +
                                  " s is past the duration " + format_seconds(duration) + " s");
  }
  std::size_t i = 0;
  while (i < ticks.size()) {
    if (!is_intervention(ticks[i])) {
      ++i;
      continue;
    }
    const std::size_t first = i;
    while (i + 1 < ticks.size() && is_intervention(ticks[i + 1]) && ticks[i + 1].action == ticks[first].action &&
           ticks[i + 1].parameters == ticks[first].parameters)
      ++i;
    const double end = i + 1 < ticks.size() ? ticks[i + 1].t : duration;
    if (end > ticks[first].t)
      track.events.push_back({ticks[first].action, ticks[first].t, end, ticks[first].parameters});
    ++i;
  }
  return track;
}

}  // namespace aura::eval
