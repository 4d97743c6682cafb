#include "aura/eval/track.hpp"
#include "aura/json/parse.hpp"
#include "aura/json/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <spdlog/fmt/fmt.h>

#include "alternatives_parse.hpp"
#include "json_fields.hpp"
#include "spans.hpp"

namespace aura::eval {

std::string format_seconds(double seconds) {
  std::string text = fmt::format("{}", seconds);
  if (text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

bool has_parameters(const Event& event) { return event.parameters.is_object() && !event.parameters.empty(); }

std::string action_label(const Event& event) {
  return has_parameters(event) ? event.skill + " " + event.parameters.dump() : event.skill;
}

std::string read_text_file(const std::string& path) { return aura::json::read_text_file_or_throw(path, kMaxLogBytes); }

nlohmann::json parse_json_text(const std::string& text, const std::string& file) {
  return aura::json::parse_text_or_throw(text, file);
}

namespace detail {

void check_interval(double start, double end, double duration, const std::string& file,
                    const std::string& pointer, std::vector<Diagnostic>& out) {
  bool finite = true;
  if (!std::isfinite(start)) {
    out.push_back({file, pointer + "/start", 0, 0,
                   "found " + format_seconds(start) + ", expected a finite number of seconds"});
    finite = false;
  }
  if (!std::isfinite(end)) {
    out.push_back({file, pointer + "/end", 0, 0,
                   "found " + format_seconds(end) + ", expected a finite number of seconds"});
    finite = false;
  }
  if (!finite) return;
  if (start < 0.0)
    out.push_back({file, pointer + "/start", 0, 0,
                   "found " + format_seconds(start) + ", expected a time >= 0"});
  if (end <= start)
    out.push_back({file, pointer + "/end", 0, 0,
                   "end " + format_seconds(end) + " <= start " + format_seconds(start)});
  if (std::isfinite(duration) && duration > 0.0 && end > duration)
    out.push_back({file, pointer + "/end", 0, 0,
                   "end " + format_seconds(end) + " is past the duration " + format_seconds(duration)});
}

// Plain events and every phase of every alternative, at their document pointers.
void check_events(const Track& track, const std::string& file, const std::string& pointer,
                  std::vector<Diagnostic>& out) {
  const auto check = [&](const Event& event, const std::string& at) {
    if (event.skill.empty()) out.push_back({file, at + "/skill", 0, 0, "found \"\", expected a skill id"});
    if (!event.parameters.is_null() && !event.parameters.is_object())
      out.push_back({file, at + "/parameters", 0, 0,
                     "found " + json_kind(event.parameters) + ", expected an object of the skill's arguments"});
    check_interval(event.start, event.end, track.duration, file, at, out);
  };
  for (std::size_t i = 0; i < track.events.size(); ++i)
    check(track.events[i], pointer + "/" + std::to_string(document_index(track, i)));
  for (std::size_t k = 0; k < track.disjunctions.size(); ++k) {
    const std::string at = pointer + "/" + std::to_string(document_index(track, k, true)) + "/alternatives/";
    const auto& alternatives = track.disjunctions[k].alternatives;
    for (std::size_t j = 0; j < alternatives.size(); ++j)
      for (std::size_t m = 0; m < alternatives[j].phases.size(); ++m)
        check(alternatives[j].phases[m],
              at + std::to_string(j) + (alternatives[j].phased ? "/phases/" + std::to_string(m) : std::string()));
  }
  check_schedule_count(track, file, pointer, out);
}

}  // namespace detail

namespace {

using detail::check_interval;

void check_duration(double duration, const std::string& file, std::vector<Diagnostic>& out) {
  if (!std::isfinite(duration) || duration <= 0.0)
    out.push_back({file, "/duration", 0, 0,
                   "found " + format_seconds(duration) + ", expected a duration > 0 seconds"});
}

}  // namespace

// One event object: skill, start, end and optional parameters. Every field is read (no
// short-circuit) so all of an event's problems are reported.
std::optional<Event> detail::parse_event(const nlohmann::json& item, const std::string& file, const std::string& at,
                                 std::vector<Diagnostic>& out) {
  if (!item.is_object()) {
    out.push_back({file, at, 0, 0, "found " + json_kind(item) + ", expected an event object"});
    return std::nullopt;
  }
  Event event;
  const bool has_skill = read_string(item, "skill", file, at, event.skill, out);
  const bool has_start = read_number(item, "start", file, at, event.start, out);
  const bool has_end = read_number(item, "end", file, at, event.end, out);
  bool parameters_ok = true;
  if (item.contains("parameters")) {
    const auto& parameters = item["parameters"];
    if (parameters.is_object()) {
      if (!parameters.empty()) event.parameters = parameters;
    } else {
      out.push_back({file, at + "/parameters", 0, 0,
                     "found " + json_kind(parameters) + ", expected an object of the skill's arguments"});
      parameters_ok = false;
    }
  }
  if (has_skill && has_start && has_end && parameters_ok) return event;
  return std::nullopt;
}

namespace {

std::vector<Event> parse_events(const nlohmann::json& array, const std::string& file, const std::string& pointer,
                                std::vector<Diagnostic>& out, std::vector<Disjunction>& disjunctions) {
  std::vector<Event> events;
  if (!array.is_array()) {
    out.push_back({file, pointer, 0, 0, "found " + json_kind(array) + ", expected an array of events"});
    return events;
  }
  for (std::size_t i = 0; i < array.size(); ++i) {
    const std::string at = pointer + "/" + std::to_string(i);
    const auto& item = array[i];
    if (item.is_object() && item.contains("alternatives")) {
      if (auto d = detail::parse_disjunction(item, file, at, events.size(), out)) disjunctions.push_back(std::move(*d));
    } else if (auto event = detail::parse_event(item, file, at, out)) {
      events.push_back(std::move(*event));
    }
  }
  return events;
}

double parse_duration(const nlohmann::json& document, const std::string& file,
                      std::vector<Diagnostic>& out) {
  double duration = 0.0;
  if (read_number(document, "duration", file, "", duration, out)) check_duration(duration, file, out);
  return duration;
}

}  // namespace

std::vector<Diagnostic> validate_track(const Track& track, const std::string& file) {
  std::vector<Diagnostic> out;
  check_duration(track.duration, file, out);
  detail::check_events(track, file, "/events", out);
  return out;
}

std::vector<Diagnostic> validate_ground_truth(const Track& track, const std::string& file) {
  auto out = validate_track(track, file);
  if (!out.empty()) return out;
  double total = 0.0;
  for (const auto& event : track.events) total += event.length();
  for (const auto& d : track.disjunctions) {
    double longest = 0.0;
    for (const auto& a : d.alternatives) longest = std::max(longest, a.length());
    total += longest;
  }
  if (total - track.duration > 1e-12 * track.duration)  // no overflow near DBL_MAX
    out.push_back({file, "/events", 0, 0,
                   std::string(track.disjunctions.empty() ? "event lengths sum" : "the longest schedule's event lengths sum") +
                       " to " + format_seconds(total) + " s, more than the duration " +
                       format_seconds(track.duration) + " s (T_wait would be negative)"});
  return out;
}

Track parse_track(const nlohmann::json& document, const std::string& file) {
  if (document.is_object() && !document.contains("events") && document.contains("interventions"))
    return parse_annotations(document, file).track();
  std::vector<Diagnostic> out;
  if (!document.is_object())
    throw DiagnosticError({{file, "", 0, 0, "found " + json_kind(document) +
                                                ", expected a track object {\"duration\", \"events\"}"}});
  Track track;
  track.duration = parse_duration(document, file, out);
  if (!document.contains("events"))
    out.push_back({file, "/events", 0, 0, "missing, expected an array of events (or \"interventions\" for annotations)"});
  else
    track.events = parse_events(document["events"], file, "/events", out, track.disjunctions);
  if (out.empty()) out = validate_track(track, file);
  if (!out.empty()) throw DiagnosticError(std::move(out));
  return track;
}

Annotations parse_annotations(const nlohmann::json& document, const std::string& file) {
  if (!document.is_object())
    throw DiagnosticError({{file, "", 0, 0, "found " + json_kind(document) + ", expected an annotations object"}});
  std::vector<Diagnostic> out;
  Annotations annotations;
  annotations.duration = parse_duration(document, file, out);
  const double duration = annotations.duration;
  const std::size_t errors_before = out.size();
  if (!document.contains("interventions"))
    out.push_back({file, "/interventions", 0, 0, "missing, expected an array of events"});
  else
    annotations.interventions = parse_events(document["interventions"], file, "/interventions", out,
                                             annotations.intervention_alternatives);
  // Indices only line up with the document when every event parsed.
  if (out.size() == errors_before) detail::check_events(annotations.track(), file, "/interventions", out);
  if (document.contains("steps")) {
    const auto& steps = document["steps"];
    if (!steps.is_array()) {
      out.push_back({file, "/steps", 0, 0, "found " + json_kind(steps) + ", expected an array of steps"});
    } else {
      for (std::size_t i = 0; i < steps.size(); ++i) {
        const std::string at = "/steps/" + std::to_string(i);
        if (!steps[i].is_object()) {
          out.push_back({file, at, 0, 0, "found " + json_kind(steps[i]) + ", expected a step object"});
          continue;
        }
        Step step;
        const bool has_step = read_string(steps[i], "step", file, at, step.step, out);
        const bool has_start = read_number(steps[i], "start", file, at, step.start, out);
        const bool has_end = read_number(steps[i], "end", file, at, step.end, out);
        if (has_step && has_start && has_end) {
          if (step.step.empty()) out.push_back({file, at + "/step", 0, 0, "found \"\", expected a step id"});
          check_interval(step.start, step.end, duration, file, at, out);
          annotations.steps.push_back(std::move(step));
        }
      }
    }
  }
  if (document.contains("state_keyframes")) {
    const auto& frames = document["state_keyframes"];
    if (!frames.is_array()) {
      out.push_back({file, "/state_keyframes", 0, 0,
                     "found " + json_kind(frames) + ", expected an array of {t, state}"});
    } else {
      double previous = -1.0;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const std::string at = "/state_keyframes/" + std::to_string(i);
        if (!frames[i].is_object()) {
          out.push_back({file, at, 0, 0, "found " + json_kind(frames[i]) + ", expected {t, state}"});
          continue;
        }
        StateKeyframe frame;
        if (!read_number(frames[i], "t", file, at, frame.t, out)) continue;
        if (!std::isfinite(frame.t) || frame.t < 0.0 || (duration > 0.0 && frame.t > duration))
          out.push_back({file, at + "/t", 0, 0,
                         "found " + format_seconds(frame.t) + ", expected a time in [0, duration]"});
        else if (frame.t < previous)
          out.push_back({file, at + "/t", 0, 0,
                         "t " + format_seconds(frame.t) + " is before the previous keyframe's " +
                             format_seconds(previous) + ", expected keyframes in time order"});
        previous = std::max(previous, frame.t);
        if (!frames[i].contains("state") || !frames[i]["state"].is_object()) {
          out.push_back({file, at + "/state", 0, 0,
                         frames[i].contains("state") ? "found " + json_kind(frames[i]["state"]) + ", expected an object"
                                                     : "missing, expected an object"});
          continue;
        }
        frame.state = frames[i]["state"];
        annotations.state_keyframes.push_back(std::move(frame));
      }
    }
  }
  if (!out.empty()) throw DiagnosticError(std::move(out));
  return annotations;
}

Track load_track(const std::string& path) { return parse_track(parse_json_text(read_text_file(path), path), path); }

Track load_ground_truth(const std::string& path) {
  Track track = load_track(path);
  auto out = validate_ground_truth(track, path);
  if (!out.empty()) throw DiagnosticError(std::move(out));
  return track;
}

Annotations load_annotations(const std::string& path) {
  return parse_annotations(parse_json_text(read_text_file(path), path), path);
}

Track normalize_predictions(const Track& predictions, double horizon) {
  const auto table = detail::SkillTable::of(predictions, Track{});
  Track out{horizon, {}};
  for (const auto& span : detail::normalized_spans(predictions, horizon, table)) {
    const Event& action = table.actions[static_cast<std::size_t>(span.skill)];
    out.events.push_back({action.skill, span.start, span.end, action.parameters});
  }
  return out;
}

namespace {

nlohmann::json event_json(const Event& event) {
  nlohmann::json item = {{"skill", event.skill}, {"start", event.start}, {"end", event.end}};
  if (has_parameters(event)) item["parameters"] = event.parameters;
  return item;
}

nlohmann::json disjunction_json(const Disjunction& d) {
  nlohmann::json alternatives = nlohmann::json::array();
  for (const auto& a : d.alternatives) {
    if (!a.phased && a.phases.size() == 1) {
      alternatives.push_back(event_json(a.phases.front()));
      continue;
    }
    nlohmann::json phases = nlohmann::json::array();
    for (const auto& p : a.phases) phases.push_back(event_json(p));
    alternatives.push_back({{"phases", std::move(phases)}});
  }
  return {{"alternatives", std::move(alternatives)}};
}

}  // namespace

nlohmann::json to_json(const Track& track) {
  nlohmann::json events = nlohmann::json::array();
  std::size_t k = 0;
  const auto flush = [&](std::size_t position) {
    for (; k < track.disjunctions.size() && track.disjunctions[k].position <= position; ++k)
      events.push_back(disjunction_json(track.disjunctions[k]));
  };
  for (std::size_t i = 0; i < track.events.size(); ++i) {
    flush(i);
    events.push_back(event_json(track.events[i]));
  }
  flush(track.events.size());
  return {{"duration", track.duration}, {"events", std::move(events)}};
}

}  // namespace aura::eval
