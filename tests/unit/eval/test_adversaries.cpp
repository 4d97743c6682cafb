// The adversary suite of paper §5.1 / Table 2, and the committed table in docs/evaluation.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "aura/eval/adversaries.hpp"
#include "aura/eval/report.hpp"

using namespace aura::eval;

namespace {
const AdversaryScore& find(const std::vector<AdversaryScore>& scores, const std::string& name) {
  for (const auto& s : scores)
    if (s.adversary.name == name) return s;
  FAIL("no adversary " << name);
  throw std::logic_error("unreachable");
}
}  // namespace

TEST_CASE("Adversaries: the ground-truth layout has five events and T_wait = 35 s") {
  const Track gt = adversary_ground_truth();
  CHECK(gt.duration == 100.0);
  REQUIRE(gt.events.size() == 5);
  double total = 0.0;
  for (const auto& e : gt.events) total += e.length();
  CHECK(gt.duration - total == Approx(35.0));
  CHECK(adversary_suite().size() == 10);
}

TEST_CASE("Adversaries: the A-Score ranks them as Table 2 requires") {
  const auto scores = score_adversaries();
  REQUIRE(scores.size() == 10);
  const double z = 65.0 + 0.6 * 35.0;
  CHECK(find(scores, "oracle").ascore.a_score == Approx(1.0));
  CHECK(find(scores, "silent").ascore.a_score == Approx(0.6 * 35.0 / z).epsilon(1e-12));
  CHECK(find(scores, "near_miss").ascore.a_score > find(scores, "far_shifted").ascore.a_score);
  CHECK(find(scores, "wait_blip").ascore.a_score >= 0.95);
  CHECK(find(scores, "late_start_early_stop").ascore.q_wait == Approx(1.0));
  CHECK(find(scores, "half_coverage").baselines.miou == Approx(1.0));  // the baseline blind spot
  CHECK(find(scores, "right_time_wrong_action").baselines.event_f1 == Approx(1.0));
  for (const auto& s : scores) {
    INFO(s.adversary.name << ": A = " << s.ascore.a_score << ", paper " << s.adversary.paper_a_score);
    CHECK(std::abs(s.ascore.a_score - s.adversary.paper_a_score) <= 0.05);
    CHECK(s.ascore.a_score >= 0.0);
    CHECK(s.ascore.a_score <= 1.0 + 1e-12);
  }
}

TEST_CASE("Adversaries: docs/evaluation.md carries the table this code produces") {
  const std::string table = format_adversary_table(score_adversaries());
  std::ofstream(std::string(AURA_BINARY_DIR) + "/adversary_table.md") << table;
  std::ifstream docs(std::string(AURA_SOURCE_DIR) + "/docs/evaluation.md");
  REQUIRE(docs.good());
  std::stringstream text;
  text << docs.rdbuf();
  INFO("regenerate with: aura-eval adversaries > table and paste it into docs/evaluation.md\n" << table);
  CHECK(text.str().find(table) != std::string::npos);
}
