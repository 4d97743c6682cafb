// Internal to aura_eval: reading and checking the "alternatives" of a ground-truth event
// (track.hpp's Disjunction). Each function appends Diagnostics naming the file and the JSON
// pointer instead of throwing, so a loader reports every problem of a file at once.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/eval/track.hpp"

namespace aura::eval::detail {

// One event object {skill, start, end, parameters?} (track.cpp).
std::optional<Event> parse_event(const nlohmann::json& item, const std::string& file, const std::string& at,
                                 std::vector<Diagnostic>& out);

// An event object with "alternatives" at `at`; `position` is the number of plain events
// before it. nullopt (with diagnostics) when anything in it is malformed.
std::optional<Disjunction> parse_disjunction(const nlohmann::json& item, const std::string& file,
                                             const std::string& at, std::size_t position,
                                             std::vector<Diagnostic>& out);

// The interval rules of an event (track.cpp): finite, 0 <= start < end <= duration.
void check_interval(double start, double end, double duration, const std::string& file, const std::string& pointer,
                    std::vector<Diagnostic>& out);
// Every plain event and every phase of every alternative, at their document pointers under
// `pointer` ("/events" or "/interventions"); then check_schedule_count.
void check_events(const Track& track, const std::string& file, const std::string& pointer,
                  std::vector<Diagnostic>& out);
// Refuses more combined schedules than the scorer compares (alternatives.hpp).
void check_schedule_count(const Track& track, const std::string& file, const std::string& pointer,
                          std::vector<Diagnostic>& out);

}  // namespace aura::eval::detail
