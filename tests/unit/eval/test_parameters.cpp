// Template skills: an intervention's action is its skill id plus its parameters, so a move
// of the wrong object neither matches nor merges with the right one (docs/evaluation.md).
#include <catch2/catch.hpp>

#include <cmath>

#include "aura/eval/ascore.hpp"
#include "aura/eval/baselines.hpp"
#include "aura/eval/decisions.hpp"
#include "aura/eval/report.hpp"
#include "aura/eval/track.hpp"

using namespace aura::eval;
using json = nlohmann::json;

namespace {
const json kRed = {{"item", "red_cuboid_1"}, {"destination", "red_zone"}};
const json kBlue = {{"item", "blue_cuboid_1"}, {"destination", "blue_zone"}};
Event move(double start, double end, const json& parameters) { return {"pick_and_place_item", start, end, parameters}; }
}  // namespace

TEST_CASE("Parameters: a run with the wrong arguments does not match and pollutes the wait") {
  // T = 20, GT move(red) [2, 6]: L = 4, T_wait = 16, Z = 4 + 0.6 * 16 = 13.6.
  const Track gt{20.0, {move(2.0, 6.0, kRed)}};
  const auto right = compute_ascore(gt, Track{20.0, {move(2.0, 6.0, kRed)}});
  CHECK(right.events.at(0).q == Approx(1.0));
  CHECK(right.a_score == Approx(1.0));
  REQUIRE(right.events[0].matched.has_value());
  CHECK(right.events[0].matched->parameters == kRed);

  // The same skill at the same time on the blue cuboid: q = 0, and its 4 s lie outside
  // Phi_{move(blue)} = {} -> T_fp = 4, q_wait = exp(-4/16); A = 0.6 * 16 / 13.6 * q_wait.
  const auto wrong = compute_ascore(gt, Track{20.0, {move(2.0, 6.0, kBlue)}});
  CHECK(wrong.events.at(0).q == 0.0);
  CHECK_FALSE(wrong.events[0].matched.has_value());
  CHECK(wrong.t_fp == Approx(4.0));
  CHECK(wrong.a_score == Approx(9.6 / 13.6 * std::exp(-0.25)));

  // Key order inside the object does not matter (canonical form); values do.
  const json reordered = json::parse(R"({"destination": "red_zone", "item": "red_cuboid_1"})");
  CHECK(compute_ascore(gt, Track{20.0, {move(2.0, 6.0, reordered)}}).a_score == Approx(1.0));
  // A bare skill is another action than the template with arguments.
  CHECK(compute_ascore(gt, Track{20.0, {{"pick_and_place_item", 2.0, 6.0}}}).events[0].q == 0.0);
}

TEST_CASE("Parameters: same-skill runs on different objects back to back are not merged") {
  // The expert moves red [2, 6] then blue [6, 10]; the run does exactly that, the second
  // move starting in the instant the first ended.
  const Track gt{20.0, {move(2.0, 6.0, kRed), move(6.0, 10.0, kBlue)}};
  const Track run{20.0, {move(2.0, 6.0, kRed), move(6.0, 10.0, kBlue)}};
  const Track normalized = normalize_predictions(run, 20.0);
  REQUIRE(normalized.events.size() == 2);
  CHECK(normalized.events[0] == move(2.0, 6.0, kRed));
  CHECK(normalized.events[1] == move(6.0, 10.0, kBlue));
  const auto r = compute_ascore(gt, run);
  CHECK(r.events.at(0).q == Approx(1.0));
  CHECK(r.events.at(1).q == Approx(1.0));
  CHECK(r.a_score == Approx(1.0));
  // Without parameters the two runs are one [2, 10] interval, 4 s = L off at one end of
  // each event: q = exp(-1) for both, the loss the rule exists to avoid.
  const Track bare_gt{20.0, {{"p", 2.0, 6.0}, {"p", 6.0, 10.0}}};
  const Track bare_run{20.0, {{"p", 2.0, 6.0}, {"p", 6.0, 10.0}}};
  CHECK(normalize_predictions(bare_run, 20.0).events == std::vector<Event>{{"p", 2.0, 10.0}});
  const auto bare = compute_ascore(bare_gt, bare_run);
  CHECK(bare.events.at(0).q == Approx(std::exp(-1.0)));
  CHECK(bare.events.at(1).q == Approx(std::exp(-1.0)));
  // Same arguments touching still merge, as same-skill intervals always did.
  CHECK(normalize_predictions(Track{20.0, {move(2.0, 6.0, kRed), move(6.0, 9.0, kRed)}}, 20.0).events ==
        std::vector<Event>{move(2.0, 9.0, kRed)});
  // The segmental baselines see two labels too.
  const auto labels = label_timeline(run, 20.0);
  REQUIRE(labels.size() == 4);
  CHECK(labels[1].label == "pick_and_place_item " + kRed.dump());
  CHECK(labels[2].label == "pick_and_place_item " + kBlue.dump());
}

TEST_CASE("Parameters: tracks without them score exactly as before") {
  const Track gt{30.0, {{"a", 2.0, 6.0}, {"b", 8.0, 14.0}, {"a", 20.0, 24.0}}};
  const Track pred{30.0, {{"a", 2.5, 6.5}, {"b", 8.0, 13.0}, {"a", 13.0, 15.0}, {"a", 21.0, 24.0}}};
  // An empty object is no parameters.
  Track empty_gt = gt, empty_pred = pred;
  for (auto& e : empty_gt.events) e.parameters = json::object();
  for (auto& e : empty_pred.events) e.parameters = json::object();
  const auto plain = compute_ascore(gt, pred);
  const auto empty = compute_ascore(empty_gt, empty_pred);
  CHECK(empty.a_score == plain.a_score);
  CHECK(empty.t_fp == plain.t_fp);
  CHECK(compute_baselines(empty_gt, empty_pred).edit == compute_baselines(gt, pred).edit);
  // Hand check of the plain figure's pollution: a [13, 15] lies outside Phi_a -> 2 s, the
  // others overrun by 0.5 s -> T_fp = 2.5.
  CHECK(plain.t_fp == Approx(2.5));
  // to_json writes no "parameters" for them, and the track reads back equal.
  const json doc = to_json(pred);
  CHECK_FALSE(doc["events"][0].contains("parameters"));
  CHECK(parse_track(doc, "pred.json") == pred);
}

TEST_CASE("Parameters: read from tracks and annotations, checked, written back") {
  const json doc = {{"duration", 20.0},
                    {"interventions", {{{"skill", "pick_and_place_item"}, {"start", 2.0}, {"end", 6.0}, {"parameters", kRed}},
                                       {{"skill", "go_home"}, {"start", 7.0}, {"end", 8.0}, {"parameters", json::object()}}}}};
  const auto annotations = parse_annotations(doc, "annotations.json");
  REQUIRE(annotations.interventions.size() == 2);
  CHECK(annotations.interventions[0].parameters == kRed);
  CHECK(annotations.interventions[1].parameters.is_null());
  CHECK(action_label(annotations.interventions[0]) ==
        R"(pick_and_place_item {"destination":"red_zone","item":"red_cuboid_1"})");
  CHECK(action_label(annotations.interventions[1]) == "go_home");
  const json written = to_json(annotations.track());
  CHECK(written["events"][0]["parameters"] == kRed);
  CHECK_FALSE(written["events"][1].contains("parameters"));

  json bad = doc;
  bad["interventions"][0]["parameters"] = "red_cuboid_1";
  try {
    parse_annotations(bad, "annotations.json");
    FAIL("accepted a string as parameters");
  } catch (const aura::DiagnosticError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].to_string() ==
          "annotations.json: /interventions/0/parameters: found string \"red_cuboid_1\", expected an object of the "
          "skill's arguments");
  }
  Track code{20.0, {move(2.0, 6.0, json::array())}};
  REQUIRE(validate_track(code, "code").size() == 1);
  CHECK(validate_track(code, "code")[0].pointer == "/events/0/parameters");
}

TEST_CASE("Parameters: decision ticks with other arguments start a new interval") {
  const std::string log =
      R"({"t": 1.0, "decision": "EXECUTE_ACTION", "action": "pick_and_place_item", "parameters": {"item": "red_cuboid_1", "destination": "red_zone"}})" "\n"
      R"({"t": 2.0, "decision": "EXECUTE_ACTION", "action": "pick_and_place_item", "parameters": {"destination": "red_zone", "item": "red_cuboid_1"}})" "\n"
      R"({"t": 3.0, "decision": "EXECUTE_ACTION", "action": "pick_and_place_item", "parameters": {"item": "blue_cuboid_1", "destination": "blue_zone"}})" "\n"
      R"({"t": 4.0, "decision": "EXECUTE_ACTION", "action": "go_home", "parameters": {}})" "\n";
  const Track track = merge_ticks(parse_decision_log(log, "decisions.jsonl"), 5.0);
  CHECK(track.events == std::vector<Event>{move(1.0, 3.0, kRed), move(3.0, 4.0, kBlue), {"go_home", 4.0, 5.0}});
  CHECK_THROWS_WITH(parse_decision_log(R"({"t": 1.0, "decision": "EXECUTE_ACTION", "action": "a", "parameters": 3})",
                                       "decisions.jsonl"),
                    Catch::Contains("decisions.jsonl:1: /parameters: found number 3, expected an object or null"));
}

TEST_CASE("Parameters: the score table and its JSON show an event's arguments") {
  const Track gt{20.0, {move(2.0, 6.0, kRed), {"go_home", 7.0, 8.0}}};
  const auto r = compute_ascore(gt, Track{20.0, {move(2.0, 6.0, kRed)}});
  const auto b = compute_baselines(gt, Track{20.0, {move(2.0, 6.0, kRed)}});
  const std::string table = format_score_table(r, b, AScoreParams{});
  CHECK(table.find(R"([2.000, 6.000]  {"destination":"red_zone","item":"red_cuboid_1"})") != std::string::npos);
  const json doc = to_json(r, b);
  CHECK(doc["events"][0]["parameters"] == kRed);
  CHECK_FALSE(doc["events"][1].contains("parameters"));
}
