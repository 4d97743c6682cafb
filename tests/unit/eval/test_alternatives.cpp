// Ground truth with alternative schedules (paper §6, aura/eval/alternatives.hpp): the
// format and its errors, scoring against the best schedule, plain tracks unchanged, and the
// alternative-schedule adversaries with the table in docs/evaluation.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "aura/eval/adversaries.hpp"
#include "aura/eval/alternatives.hpp"
#include "aura/eval/report.hpp"

using namespace aura::eval;
using nlohmann::json;

namespace {

const AdversaryScore& find(const std::vector<AdversaryScore>& scores, const std::string& name) {
  for (const auto& s : scores)
    if (s.adversary.name == name) return s;
  FAIL("no adversary " << name);
  throw std::logic_error("unreachable");
}

// Every diagnostic of a refused document, one per line as "pointer: message".
std::string errors_of(const json& document) {
  try {
    (void)parse_track(document, "gt.json");
  } catch (const aura::DiagnosticError& e) {
    std::string out;
    for (const auto& d : e.diagnostics()) out += d.file + ": " + d.pointer + ": " + d.message + "\n";
    return out;
  }
  return "";
}

const json kDocument = json::parse(R"({"duration": 100.0, "events": [
  {"skill": "a", "start": 10.0, "end": 26.0},
  {"alternatives": [{"skill": "b", "start": 29.0, "end": 44.0},
                    {"phases": [{"skill": "c", "start": 29.0, "end": 35.0}, {"skill": "d", "start": 37.0, "end": 44.0}]}]},
  {"skill": "e", "start": 51.0, "end": 63.0}]})");

}  // namespace

TEST_CASE("Alternatives: parsed in document order and written back the same") {
  const Track gt = parse_track(kDocument, "gt.json");
  REQUIRE(gt.events.size() == 2);
  REQUIRE(gt.disjunctions.size() == 1);
  CHECK(gt.disjunctions[0].position == 1);
  REQUIRE(gt.disjunctions[0].alternatives.size() == 2);
  CHECK(gt.disjunctions[0].alternatives[1].phases.size() == 2);
  CHECK(gt.disjunctions[0].alternatives[1].length() == 13.0);
  CHECK(document_index(gt, 0) == 0);
  CHECK(document_index(gt, 1) == 2);
  CHECK(document_index(gt, 0, true) == 1);
  CHECK(to_json(gt) == kDocument);
  CHECK(schedule_count(gt) == 2);
  const Track second = resolve_schedule(gt, {1});
  REQUIRE(second.events.size() == 4);
  CHECK(second.events[1].skill == "c");
  CHECK(second.events[2].skill == "d");
  CHECK(second.events[3].skill == "e");
  CHECK_THROWS_AS(resolve_schedule(gt, {2}), std::invalid_argument);
  CHECK_THROWS_AS(resolve_schedule(gt, {}), std::invalid_argument);
  // An annotations file's interventions take alternatives the same way.
  json annotations = {{"duration", 100.0}, {"interventions", kDocument["events"]}};
  CHECK(parse_annotations(annotations, "annotations.json").track() == gt);
}

TEST_CASE("Alternatives: malformed ones are refused with the file, the pointer and what was expected") {
  json both = kDocument;
  both["events"][1]["skill"] = "b";
  CHECK(errors_of(both) ==
        "gt.json: /events/1/skill: found beside \"alternatives\", expected either an event's skill, start and end or "
        "its alternatives, not both\n");
  json empty = kDocument;
  empty["events"][1]["alternatives"] = json::array();
  CHECK(errors_of(empty) ==
        "gt.json: /events/1/alternatives: found an empty array, expected a non-empty array of alternative schedules\n");
  json not_object = kDocument;
  not_object["events"][1]["alternatives"][0] = 3;
  CHECK(errors_of(not_object) == "gt.json: /events/1/alternatives/0: found number 3, expected an alternative: an event "
                                 "{skill, start, end} or {\"phases\": [events]}\n");
  json nested = kDocument;
  nested["events"][1]["alternatives"][1]["phases"][0] = {{"alternatives", json::array()}};
  CHECK(errors_of(nested) == "gt.json: /events/1/alternatives/1/phases/0/alternatives: found alternatives inside an "
                             "alternative, expected one event (alternatives do not nest)\n");
  json no_phases = kDocument;
  no_phases["events"][1]["alternatives"][1]["phases"] = "c";
  CHECK(errors_of(no_phases) == "gt.json: /events/1/alternatives/1/phases: found string \"c\", expected a non-empty "
                                "array of events (the alternative's phases)\n");
  json late = kDocument;
  late["events"][1]["alternatives"][1]["phases"][1]["end"] = 120.0;
  late["events"][2]["start"] = -1.0;
  CHECK(errors_of(late) == "gt.json: /events/2/start: found -1.0, expected a time >= 0\n"
                           "gt.json: /events/1/alternatives/1/phases/1/end: end 120.0 is past the duration 100.0\n");
  json missing = kDocument;
  missing["events"][1]["alternatives"][0].erase("end");
  CHECK(errors_of(missing).find("gt.json: /events/1/alternatives/0/end: missing") == 0);
  // The scorer compares every schedule, so too many are refused.
  json many = {{"duration", 1000.0}, {"events", json::array()}};
  for (int i = 0; i < 17; ++i)
    many["events"].push_back({{"alternatives", {{{"skill", "x"}, {"start", i}, {"end", i + 0.5}},
                                                {{"skill", "y"}, {"start", i}, {"end", i + 0.5}}}}});
  CHECK(errors_of(many) == "gt.json: /events: the alternatives combine into more than 65536 schedules, expected at "
                           "most that many (the scorer compares every one)\n");
  // The longest schedule must leave a wait time.
  const Track tight = parse_track(json::parse(R"({"duration": 10.0, "events": [{"alternatives": [
      {"skill": "a", "start": 0.0, "end": 5.0}, {"phases": [{"skill": "b", "start": 0.0, "end": 10.0},
      {"skill": "c", "start": 0.0, "end": 1.0}]}]}]})"), "gt.json");
  const auto problems = validate_ground_truth(tight, "gt.json");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].message ==
        "the longest schedule's event lengths sum to 11.0 s, more than the duration 10.0 s (T_wait would be negative)");
  // Predictions cannot have alternatives.
  const Track gt = parse_track(kDocument, "gt.json");
  CHECK_THROWS_AS(compute_ascore(resolve_schedule(gt, {0}), gt), std::invalid_argument);
}

TEST_CASE("Alternatives: the score is the best schedule's, every term from that one schedule") {
  const Track gt = parse_track(kDocument, "gt.json");
  for (std::size_t k : {0u, 1u}) {
    const Track plan = resolve_schedule(gt, {k});
    const AScoreResult r = compute_ascore(gt, plan);
    CHECK(r.a_score == Approx(1.0).epsilon(1e-12));
    CHECK(r.alternatives == std::vector<std::size_t>{k});
    CHECK(r.events.size() == plan.events.size());
  }
  // A prediction that matches neither plan exactly: the best of the two plain scores,
  // bit for bit, with that schedule's T_wait and Z.
  const Track prediction{100.0, {{"a", 11.0, 27.0}, {"c", 30.0, 35.0}, {"b", 36.0, 44.0}, {"e", 50.0, 60.0}}};
  const AScoreResult first = compute_ascore(resolve_schedule(gt, {0}), prediction);
  const AScoreResult second = compute_ascore(resolve_schedule(gt, {1}), prediction);
  const AScoreResult best = compute_ascore(gt, prediction);
  const bool second_wins = second.a_score > first.a_score;
  CHECK(best.a_score == std::max(first.a_score, second.a_score));
  CHECK(best.t_wait == (second_wins ? second.t_wait : first.t_wait));
  CHECK(best.alternatives == std::vector<std::size_t>{second_wins ? 1u : 0u});
  CHECK(best_schedule(gt, prediction).ground_truth == resolve_schedule(gt, best.alternatives));
}

TEST_CASE("Alternatives: plain ground truth, or one alternative each, scores bit-identically to before") {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    Track plain{100.0, {}};
    Track wrapped{100.0, {}};
    Track prediction{100.0, {}};
    double t = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double start = t + 5.0 * u(rng), end = start + 1.0 + 10.0 * u(rng);
      t = end;
      const Event e{std::string(1, static_cast<char>('a' + i % 3)), start, end};
      plain.events.push_back(e);
      if (i % 2 == 0) wrapped.events.push_back(e);
      else wrapped.disjunctions.push_back(Disjunction{wrapped.events.size(), {Alternative{{e}, false}}});
      prediction.events.push_back({e.skill, start + 4.0 * (u(rng) - 0.5), end + 4.0 * (u(rng) - 0.5)});
    }
    const AScoreResult a = compute_ascore(plain, prediction);
    const AScoreResult b = compute_ascore(wrapped, prediction);
    CHECK(a.alternatives.empty());
    CHECK(a.a_score == b.a_score);
    CHECK(a.t_fp == b.t_fp);
    CHECK(resolve_schedule(wrapped, std::vector<std::size_t>(wrapped.disjunctions.size(), 0)) == plain);
  }
}

TEST_CASE("Alternative-schedule adversaries: either plan scores as the oracle, a mix is penalised") {
  const auto scores = score_dtn_adversaries();
  const AScoreResult oracle = compute_ascore(adversary_ground_truth(), adversary_ground_truth());
  const auto& first = find(scores, "first_alternative");
  const auto& second = find(scores, "second_alternative");
  CHECK(first.ascore.a_score == oracle.a_score);
  CHECK(second.ascore.a_score == oracle.a_score);
  CHECK(second.ascore.alternatives == std::vector<std::size_t>{1});
  CHECK(first.ascore.alternatives == std::vector<std::size_t>{0});
  // Mixing the plans: worse than either plan followed, and exactly the better of the two
  // plain scores (so a mix never gets credit from both).
  const Track gt = dtn_adversary_ground_truth();
  for (const char* name : {"mixed_alternatives", "both_alternatives", "second_unfinished"}) {
    INFO(name);
    const auto& s = find(scores, name);
    const double vs_first = compute_ascore(resolve_schedule(gt, {0}), s.adversary.predictions).a_score;
    const double vs_second = compute_ascore(resolve_schedule(gt, {1}), s.adversary.predictions).a_score;
    CHECK(s.ascore.a_score == std::max(vs_first, vs_second));
    CHECK(s.ascore.a_score < 0.95);  // the clean plans score 1
  }
  CHECK(find(scores, "mixed_alternatives").ascore.t_fp > 0.0);
  CHECK(find(scores, "both_alternatives").ascore.t_fp > 0.0);
  // Silent: the wait mass of the schedule with the most wait (the second, T_wait = 37 s).
  const auto& silent = find(scores, "silent");
  CHECK(silent.ascore.alternatives == std::vector<std::size_t>{1});
  CHECK(silent.ascore.a_score == Approx(0.6 * 37.0 / (63.0 + 0.6 * 37.0)).epsilon(1e-12));
}

TEST_CASE("Alternative-schedule adversaries: docs/evaluation.md carries the table this code produces") {
  const std::string table = format_dtn_adversary_table(score_dtn_adversaries());
  std::ifstream docs(std::string(AURA_SOURCE_DIR) + "/docs/evaluation.md");
  REQUIRE(docs.good());
  std::stringstream text;
  text << docs.rdbuf();
  INFO("regenerate with: aura-eval adversaries --alternatives and paste it into docs/evaluation.md\n" << table);
  CHECK(text.str().find(table) != std::string::npos);
}
