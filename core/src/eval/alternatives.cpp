#include "aura/eval/alternatives.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>

#include "alternatives_parse.hpp"
#include "json_fields.hpp"

namespace aura::eval {

double Alternative::length() const {
  double total = 0.0;
  for (const auto& phase : phases) total += phase.length();
  return total;
}

std::size_t document_index(const Track& track, std::size_t index, bool disjunction) {
  if (disjunction) return track.disjunctions.at(index).position + index;
  std::size_t before = 0;  // disjunctions listed before plain event `index`
  for (const auto& d : track.disjunctions) before += d.position <= index ? 1 : 0;
  return index + before;
}

std::size_t schedule_count(const Track& ground_truth) {
  std::size_t count = 1;
  for (const auto& d : ground_truth.disjunctions) {
    const std::size_t n = d.alternatives.size();
    if (n == 0) return 0;
    if (count > (kMaxSchedules + 1) / n) return kMaxSchedules + 1;
    count = std::min(count * n, kMaxSchedules + 1);
  }
  return count;
}

Track resolve_schedule(const Track& ground_truth, const std::vector<std::size_t>& choice) {
  if (choice.size() != ground_truth.disjunctions.size())
    throw std::invalid_argument("a schedule chooses " + std::to_string(choice.size()) + " alternatives for " +
                                std::to_string(ground_truth.disjunctions.size()) + " disjunctions");
  Track out{ground_truth.duration, {}};
  std::size_t k = 0;
  const auto flush = [&](std::size_t position) {
    for (; k < ground_truth.disjunctions.size() && ground_truth.disjunctions[k].position <= position; ++k) {
      const auto& alternatives = ground_truth.disjunctions[k].alternatives;
      if (choice[k] >= alternatives.size())
        throw std::invalid_argument("alternative " + std::to_string(choice[k]) + " of disjunction " +
                                    std::to_string(k) + " does not exist");
      for (const auto& phase : alternatives[choice[k]].phases) out.events.push_back(phase);
    }
  };
  for (std::size_t i = 0; i < ground_truth.events.size(); ++i) {
    flush(i);
    out.events.push_back(ground_truth.events[i]);
  }
  flush(ground_truth.events.size());
  return out;
}

BestSchedule best_schedule(const Track& ground_truth, const Track& predictions, const AScoreParams& params) {
  const std::size_t count = schedule_count(ground_truth);
  if (count == 0 || count > kMaxSchedules)
    throw std::invalid_argument("the ground truth's alternatives give " +
                                std::string(count == 0 ? "no schedule" : "more than " + std::to_string(kMaxSchedules) +
                                                                             " schedules"));
  std::vector<std::size_t> choice(ground_truth.disjunctions.size(), 0);
  std::optional<BestSchedule> best;
  for (std::size_t n = 0; n < count; ++n) {
    Track resolved = resolve_schedule(ground_truth, choice);
    AScoreResult result = compute_ascore(resolved, predictions, params);
    if (!best || result.a_score > best->result.a_score) {
      result.alternatives = choice;
      best = BestSchedule{choice, std::move(resolved), std::move(result)};
    }
    // Odometer, last disjunction fastest: lexicographic order of the choices.
    for (std::size_t k = choice.size(); k-- > 0;) {
      if (++choice[k] < ground_truth.disjunctions[k].alternatives.size()) break;
      choice[k] = 0;
    }
  }
  return std::move(*best);
}

Track chosen_schedule(const Track& ground_truth, const AScoreResult& result) {
  if (ground_truth.disjunctions.empty()) return ground_truth;
  return resolve_schedule(ground_truth, result.alternatives);
}

namespace detail {

namespace {

const char* const kEventKeys[] = {"skill", "start", "end", "parameters"};

std::string kind_of(const nlohmann::json& value) {
  return value.is_array() && value.empty() ? "an empty array" : json_kind(value);
}

std::optional<Alternative> parse_alternative(const nlohmann::json& alt, const std::string& file,
                                             const std::string& at, std::vector<Diagnostic>& out) {
  if (!alt.is_object()) {
    out.push_back({file, at, 0, 0,
                   "found " + json_kind(alt) + ", expected an alternative: an event {skill, start, end} or "
                                               "{\"phases\": [events]}"});
    return std::nullopt;
  }
  const auto phase = [&](const nlohmann::json& item, const std::string& pointer) -> std::optional<Event> {
    if (item.is_object() && item.contains("alternatives")) {
      out.push_back({file, pointer + "/alternatives", 0, 0,
                     "found alternatives inside an alternative, expected one event (alternatives do not nest)"});
      return std::nullopt;
    }
    return parse_event(item, file, pointer, out);
  };
  Alternative a;
  bool ok = true;
  if (!alt.contains("phases")) {
    auto event = phase(alt, at);
    if (!event) return std::nullopt;
    a.phases.push_back(std::move(*event));
    return a;
  }
  a.phased = true;
  for (const char* key : kEventKeys)
    if (alt.contains(key)) {
      out.push_back({file, at + "/" + key, 0, 0,
                     "found beside \"phases\", expected either one event's fields or \"phases\", not both"});
      ok = false;
    }
  const auto& phases = alt["phases"];
  if (!phases.is_array() || phases.empty()) {
    out.push_back({file, at + "/phases", 0, 0,
                   "found " + kind_of(phases) + ", expected a non-empty array of events (the alternative's phases)"});
    return std::nullopt;
  }
  for (std::size_t m = 0; m < phases.size(); ++m) {
    auto event = phase(phases[m], at + "/phases/" + std::to_string(m));
    if (event) a.phases.push_back(std::move(*event));
    else ok = false;
  }
  if (!ok) return std::nullopt;
  return a;
}

}  // namespace

std::optional<Disjunction> parse_disjunction(const nlohmann::json& item, const std::string& file,
                                             const std::string& at, std::size_t position,
                                             std::vector<Diagnostic>& out) {
  bool ok = true;
  for (const char* key : kEventKeys)
    if (item.contains(key)) {
      out.push_back({file, at + "/" + key, 0, 0,
                     "found beside \"alternatives\", expected either an event's skill, start and end or its "
                     "alternatives, not both"});
      ok = false;
    }
  const auto& alternatives = item["alternatives"];
  if (!alternatives.is_array() || alternatives.empty()) {
    out.push_back({file, at + "/alternatives", 0, 0,
                   "found " + kind_of(alternatives) + ", expected a non-empty array of alternative schedules"});
    return std::nullopt;
  }
  Disjunction d;
  d.position = position;
  for (std::size_t j = 0; j < alternatives.size(); ++j) {
    auto a = parse_alternative(alternatives[j], file, at + "/alternatives/" + std::to_string(j), out);
    if (a) d.alternatives.push_back(std::move(*a));
    else ok = false;
  }
  if (!ok) return std::nullopt;
  return d;
}

void check_schedule_count(const Track& track, const std::string& file, const std::string& pointer,
                          std::vector<Diagnostic>& out) {
  if (schedule_count(track) <= kMaxSchedules) return;
  out.push_back({file, pointer, 0, 0,
                 "the alternatives combine into more than " + std::to_string(kMaxSchedules) +
                     " schedules, expected at most that many (the scorer compares every one)"});
}

}  // namespace detail

}  // namespace aura::eval
