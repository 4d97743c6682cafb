// aura/eval/track.hpp -- intervention tracks and episode annotations (DESIGN §9).
//
// A Track is a timeline of skill intervals on [0, duration] in seconds: either the ground
// truth G of an episode or a prediction P. Loaders validate everything the scorer relies
// on (finite numbers, 0 <= start < end <= duration, duration > 0, non-empty skill ids) and
// report each problem as an aura::Diagnostic naming the file and JSON pointer; they throw
// aura::DiagnosticError with every problem found. A ground-truth file may be a track or an
// episode's annotations.json (its "interventions" are the events).
//
// An event may carry "parameters", a JSON object (a template skill's arguments, e.g.
// pick_and_place_item's item and destination). An event's action is its skill id plus its
// parameters in canonical form (keys sorted, compact JSON); events without parameters, or
// with an empty object, are the bare skill. Matching, merging and pollution work on
// actions, so a run with the wrong arguments is a different action (docs/evaluation.md).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::eval {

struct Event {
  std::string skill;
  double start = 0.0;
  double end = 0.0;
  nlohmann::json parameters = nullptr;  // null or an object; {} counts as none
  double length() const { return end - start; }
  bool operator==(const Event&) const = default;
};

// True when the event names arguments (a non-empty parameters object).
bool has_parameters(const Event& event);
// The action as people read it: "skill" or "skill {\"item\":\"a\",...}" (canonical JSON).
std::string action_label(const Event& event);

// Alternative schedules (a disjunctive temporal network, paper §6): a ground-truth
// intervention that any one of several schedules satisfies. An alternative is one or more
// phases, each an event with its own skill and interval. aura/eval/alternatives.hpp scores
// a prediction against the best-matching combination (docs/evaluation.md).
struct Alternative {
  std::vector<Event> phases;  // at least one
  bool phased = false;        // written as {"phases": [...]} rather than as one event
  double length() const;      // sum of the phases' lengths
  bool operator==(const Alternative&) const = default;
};

struct Disjunction {
  std::size_t position = 0;               // in document order, right before events[position]
  std::vector<Alternative> alternatives;  // at least one
  bool operator==(const Disjunction&) const = default;
};

struct Track {
  double duration = 0.0;
  std::vector<Event> events;                    // the plain (single-schedule) events
  std::vector<Disjunction> disjunctions = {};   // ground truth only; ordered by position
  bool operator==(const Track&) const = default;
};

struct Step {
  std::string step;
  double start = 0.0;
  double end = 0.0;
};

struct StateKeyframe {
  double t = 0.0;
  nlohmann::json state;  // an object: variable -> value (a partial update, see docs)
};

struct Annotations {
  double duration = 0.0;
  std::vector<Event> interventions;
  std::vector<Disjunction> intervention_alternatives = {};  // interventions with "alternatives"
  std::vector<Step> steps;
  std::vector<StateKeyframe> state_keyframes;
  Track track() const { return Track{duration, interventions, intervention_alternatives}; }
};

// Where a track's plain event `index` (or, with `disjunction`, its disjunction `index`)
// stands in the document's array, which lists both in one order.
std::size_t document_index(const Track& track, std::size_t index, bool disjunction = false);

// Checks a track built in code; `file` only labels the diagnostics. Empty when valid.
std::vector<Diagnostic> validate_track(const Track& track, const std::string& file);

// Ground truth must also leave a non-negative wait time (sum of event lengths <= T).
std::vector<Diagnostic> validate_ground_truth(const Track& track, const std::string& file);

// Parse a track document ({"duration", "events"}) or, when it has "interventions" instead
// of "events", an annotations document. Throws DiagnosticError.
Track parse_track(const nlohmann::json& document, const std::string& file);
Annotations parse_annotations(const nlohmann::json& document, const std::string& file);

// Parse JSON text, reporting syntax errors with line:column. Throws DiagnosticError.
nlohmann::json parse_json_text(const std::string& text, const std::string& file);
// A run's logs (decisions.jsonl, intent.jsonl) may be long: an hour at 10 Hz is ~70 MB.
inline constexpr std::size_t kMaxLogBytes = std::size_t{1} << 30;  // 1 GiB
// Read a whole regular file of at most kMaxLogBytes (aura/json/text_file.hpp); anything
// else is a DiagnosticError naming it and saying what it is.
std::string read_text_file(const std::string& path);

Track load_track(const std::string& path);
Track load_ground_truth(const std::string& path);  // load_track + validate_ground_truth
Annotations load_annotations(const std::string& path);

// The prediction set P the A-Score is defined on: every interval clipped to [0, horizon],
// empty ones dropped, and same-action intervals (same skill and parameters) that overlap or
// touch merged into one. Result ordered by (start, action, end).
Track normalize_predictions(const Track& predictions, double horizon);

nlohmann::json to_json(const Track& track);  // events with parameters keep them

// Seconds as the diagnostics print them: shortest round-trip form, always with a point
// ("4.0", "12.25", "1e+20").
std::string format_seconds(double seconds);

}  // namespace aura::eval
