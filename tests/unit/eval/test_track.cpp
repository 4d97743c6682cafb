// Track and annotation loaders: every refusal names the file, the JSON pointer and why.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "aura/eval/track.hpp"

using namespace aura::eval;
using nlohmann::json;

namespace {
std::vector<std::string> errors_of(const json& document, bool as_ground_truth = false) {
  try {
    const Track track = parse_track(document, "pred.json");
    if (as_ground_truth) {
      std::vector<std::string> out;
      for (const auto& d : validate_ground_truth(track, "pred.json")) out.push_back(d.to_string());
      return out;
    }
  } catch (const aura::DiagnosticError& error) {
    std::vector<std::string> out;
    for (const auto& d : error.diagnostics()) out.push_back(d.to_string());
    return out;
  }
  return {};
}
json track_with(const json& event, double duration = 100.0) {
  return {{"duration", duration}, {"events", json::array({{{"skill", "a"}, {"start", 1.0}, {"end", 2.0}}, event})}};
}
}  // namespace

TEST_CASE("Track: a valid track and an annotations document both parse") {
  const json track = {{"duration", 100.0},
                      {"events", {{{"skill", "fetch"}, {"start", 12.0}, {"end", 20.5}}}}};
  const Track parsed = parse_track(track, "t.json");
  CHECK(parsed.duration == 100.0);
  REQUIRE(parsed.events.size() == 1);
  CHECK(parsed.events[0] == Event{"fetch", 12.0, 20.5});
  CHECK(to_json(parsed) == track);

  const json annotations = {{"duration", 50.0},
                            {"interventions", {{{"skill", "hold"}, {"start", 1.0}, {"end", 3.0}}}},
                            {"steps", {{{"step", "s1"}, {"start", 0.0}, {"end", 10.0}}}},
                            {"state_keyframes", {{{"t", 0.0}, {"state", {{"layers", 0}}}}}}};
  const Track from_annotations = parse_track(annotations, "annotations.json");
  CHECK(from_annotations.duration == 50.0);
  CHECK(from_annotations.events == std::vector<Event>{{"hold", 1.0, 3.0}});
  const Annotations full = parse_annotations(annotations, "annotations.json");
  CHECK(full.steps.size() == 1);
  CHECK(full.state_keyframes.at(0).state["layers"] == 0);
}

TEST_CASE("Track: each kind of invalid event is refused with file, pointer and reason") {
  CHECK(errors_of(track_with({{"skill", "b"}, {"start", 5.0}, {"end", 4.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/end: end 4.0 <= start 5.0"});
  CHECK(errors_of(track_with({{"skill", "b"}, {"start", 5.0}, {"end", 5.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/end: end 5.0 <= start 5.0"});
  CHECK(errors_of(track_with({{"skill", "b"}, {"start", -1.0}, {"end", 4.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/start: found -1.0, expected a time >= 0"});
  CHECK(errors_of(track_with({{"skill", "b"}, {"start", 90.0}, {"end", 120.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/end: end 120.0 is past the duration 100.0"});
  CHECK(errors_of(track_with({{"skill", "b"}, {"start", "3"}, {"end", 4.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/start: found string \"3\", expected a number"});
  CHECK(errors_of(track_with({{"skill", "b"}, {"end", 4.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/start: missing, expected a number"});
  CHECK(errors_of(track_with({{"skill", ""}, {"start", 1.0}, {"end", 4.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/skill: found \"\", expected a skill id"});
  CHECK(errors_of(track_with({{"skill", 7}, {"start", 1.0}, {"end", 4.0}})) ==
        std::vector<std::string>{"pred.json: /events/1/skill: found number 7, expected a string"});
  CHECK(errors_of(track_with(json::array())) ==
        std::vector<std::string>{"pred.json: /events/1: found array, expected an event object"});
}

TEST_CASE("Track: the duration must be a positive finite number") {
  CHECK(errors_of(json{{"duration", 0.0}, {"events", json::array()}}) ==
        std::vector<std::string>{"pred.json: /duration: found 0.0, expected a duration > 0 seconds"});
  CHECK(errors_of(json{{"duration", -5}, {"events", json::array()}}) ==
        std::vector<std::string>{"pred.json: /duration: found -5.0, expected a duration > 0 seconds"});
  CHECK(errors_of(json{{"events", json::array()}}) ==
        std::vector<std::string>{"pred.json: /duration: missing, expected a number"});
  CHECK(errors_of(json{{"duration", 10.0}}).at(0).find("/events: missing") != std::string::npos);
  CHECK(errors_of(json::array()).at(0).find("expected a track object") != std::string::npos);
}

TEST_CASE("Track: non-finite numbers (NaN, overflowing literals) are refused") {
  // JSON has no NaN literal and nlohmann refuses 1e999; both are syntax errors with a place.
  try {
    parse_json_text("{\"duration\": 100,\n \"events\": [{\"skill\": \"a\", \"start\": 1e999, \"end\": 5}]}", "p.json");
    FAIL("accepted an overflowing number");
  } catch (const aura::DiagnosticError& error) {
    CHECK(error.diagnostics().at(0).to_string() ==
          "p.json:2:37: invalid JSON: number overflow parsing '1e999', expected a finite number");
  }
  // A document built in code can still carry infinities and NaN.
  const json infinite = {{"duration", 100.0},
                         {"events", {{{"skill", "a"}, {"start", std::numeric_limits<double>::infinity()}, {"end", 5.0}}}}};
  try {
    parse_track(infinite, "p.json");
    FAIL("accepted an infinite start");
  } catch (const aura::DiagnosticError& error) {
    CHECK(error.diagnostics().at(0).to_string() == "p.json: /events/0/start: found inf, expected a finite number");
  }
  const Track with_nan{10.0, {{"a", std::numeric_limits<double>::quiet_NaN(), 5.0}}};
  const auto problems = validate_track(with_nan, "code");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].pointer == "/events/0/start");
  CHECK(problems[0].message == "found nan, expected a finite number of seconds");
  CHECK(validate_track(Track{std::nan(""), {}}, "code").at(0).pointer == "/duration");
}

TEST_CASE("Track: every problem of a file is reported in one pass") {
  const json document = {{"duration", 10.0},
                         {"events",
                          {{{"skill", "a"}, {"start", 3.0}, {"end", 2.0}},
                           {{"skill", "b"}, {"start", 1.0}, {"end", 2.0}},
                           {{"skill", "c"}, {"start", -1.0}, {"end", 12.0}}}}};
  CHECK(errors_of(document) == std::vector<std::string>{"pred.json: /events/0/end: end 2.0 <= start 3.0",
                                                        "pred.json: /events/2/start: found -1.0, expected a time >= 0",
                                                        "pred.json: /events/2/end: end 12.0 is past the duration 10.0"});
}

TEST_CASE("Track: ground truth must leave a non-negative wait time") {
  const json document = {{"duration", 10.0},
                         {"events", {{{"skill", "a"}, {"start", 0.0}, {"end", 8.0}},
                                     {{"skill", "a"}, {"start", 2.0}, {"end", 9.0}}}}};
  const auto errors = errors_of(document, true);
  REQUIRE(errors.size() == 1);
  CHECK(errors[0] == "pred.json: /events: event lengths sum to 15.0 s, more than the duration 10.0 s (T_wait would be negative)");
}

TEST_CASE("Annotations: steps and keyframes are checked") {
  const json document = {{"duration", 20.0},
                         {"interventions", {{{"skill", "a"}, {"start", 30.0}, {"end", 31.0}}}},
                         {"steps", {{{"step", "s1"}, {"start", 4.0}, {"end", 2.0}}, {{"start", 1.0}, {"end", 2.0}}}},
                         {"state_keyframes", {{{"t", 5.0}, {"state", {{"x", 1}}}}, {{"t", 3.0}, {"state", {{"x", 2}}}},
                                              {{"t", 6.0}, {"state", 4}}}}};
  std::vector<std::string> errors;
  try {
    parse_annotations(document, "annotations.json");
  } catch (const aura::DiagnosticError& error) {
    for (const auto& d : error.diagnostics()) errors.push_back(d.to_string());
  }
  CHECK(errors == std::vector<std::string>{
                      "annotations.json: /interventions/0/end: end 31.0 is past the duration 20.0",
                      "annotations.json: /steps/0/end: end 2.0 <= start 4.0",
                      "annotations.json: /steps/1/step: missing, expected a string",
                      "annotations.json: /state_keyframes/1/t: t 3.0 is before the previous keyframe's 5.0, expected "
                      "keyframes in time order",
                      "annotations.json: /state_keyframes/2/state: found number 4, expected an object"});
}

TEST_CASE("JSON text: syntax errors carry line and column") {
  try {
    parse_json_text("{\n  \"duration\": 10,\n  \"events\": [,]\n}", "bad.json");
    FAIL("accepted broken JSON");
  } catch (const aura::DiagnosticError& error) {
    const auto& d = error.diagnostics().at(0);
    CHECK(d.file == "bad.json");
    CHECK(d.line == 3);
    CHECK(d.column == 14);
    CHECK(d.message.find("invalid JSON") == 0);
  }
  CHECK_THROWS_AS(read_text_file("/nonexistent/track.json"), aura::DiagnosticError);
}

TEST_CASE("format_seconds prints a point on whole numbers") {
  CHECK(format_seconds(4.0) == "4.0");
  CHECK(format_seconds(12.25) == "12.25");
  CHECK(format_seconds(-1.0) == "-1.0");
  CHECK(format_seconds(std::numeric_limits<double>::infinity()) == "inf");
}
