// Hand-derived A-Score cases: every term worked out from Eq. 3-6 in the comments.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "aura/eval/ascore.hpp"

using namespace aura::eval;

TEST_CASE("A-Score: one event, a late start and an end inside the event") {
  // T = 10, GT a [2, 6]: L = 4, T_wait = 6, Z = 4 + 0.6 * 6 = 7.6.
  // Pred a [3, 6]: ds = 1, de = 0, sigma = 4 -> q = exp(-1/16). Inside Phi_a -> T_fp = 0.
  const Track gt{10.0, {{"a", 2.0, 6.0}}};
  const auto r = compute_ascore(gt, Track{10.0, {{"a", 3.0, 6.0}}});
  CHECK(r.t_wait == Approx(6.0));
  CHECK(r.z == Approx(7.6));
  CHECK(r.events.at(0).q == Approx(std::exp(-1.0 / 16.0)));
  CHECK(r.t_fp == Approx(0.0));
  CHECK(r.q_wait == Approx(1.0));
  CHECK(r.task_term == Approx(4.0 / 7.6 * std::exp(-1.0 / 16.0)));
  CHECK(r.wait_term == Approx(3.6 / 7.6));
  CHECK(r.a_score == Approx(r.task_term + r.wait_term));
  REQUIRE(r.events[0].matched.has_value());
  CHECK(r.events[0].matched->start == 3.0);
}

TEST_CASE("A-Score: a prediction overrunning into the wait region pollutes it") {
  // Pred a [3, 8]: ds = 1, de = 2 -> q = exp(-(1 + 4)/16). |I| = 5, |I n [2,6]| = 3 -> T_fp = 2,
  // q_wait = exp(-2/6).
  const Track gt{10.0, {{"a", 2.0, 6.0}}};
  const auto r = compute_ascore(gt, Track{10.0, {{"a", 3.0, 8.0}}});
  CHECK(r.events[0].q == Approx(std::exp(-5.0 / 16.0)));
  CHECK(r.t_fp == Approx(2.0));
  CHECK(r.q_wait == Approx(std::exp(-2.0 / 6.0)));
  CHECK(r.a_score == Approx(4.0 / 7.6 * std::exp(-5.0 / 16.0) + 3.6 / 7.6 * std::exp(-1.0 / 3.0)));
}

TEST_CASE("A-Score: overlapping same-skill GT events both claim one prediction") {
  // T = 20, GT a [0, 4] and a [2, 6]: L = 4 each, sum 8, T_wait = 12, Z = 8 + 7.2 = 15.2.
  // Pred a [1, 5]: for each event ds = de = 1, sigma = 4 -> q = exp(-2/16).
  // Phi_a = [0, 6] contains the prediction -> T_fp = 0, q_wait = 1.
  const Track gt{20.0, {{"a", 0.0, 4.0}, {"a", 2.0, 6.0}}};
  const auto r = compute_ascore(gt, Track{20.0, {{"a", 1.0, 5.0}}});
  CHECK(r.z == Approx(15.2));
  CHECK(r.events[0].q == Approx(std::exp(-0.125)));
  CHECK(r.events[1].q == Approx(std::exp(-0.125)));
  CHECK(r.events[0].matched == r.events[1].matched);
  CHECK(r.t_fp == Approx(0.0));
  CHECK(r.a_score == Approx(8.0 / 15.2 * std::exp(-0.125) + 7.2 / 15.2));
}

TEST_CASE("A-Score: a prediction of a skill absent from the GT is pure pollution") {
  // T = 10, GT a [0, 5]: Z = 5 + 0.6 * 5 = 8. Pred a [0, 5] (q = 1) and b [6, 8]:
  // b has no Phi_b -> T_fp = 2, q_wait = exp(-2/5).
  const Track gt{10.0, {{"a", 0.0, 5.0}}};
  const Track pred{10.0, {{"a", 0.0, 5.0}, {"b", 6.0, 8.0}}};
  const auto r = compute_ascore(gt, pred);
  CHECK(r.events[0].q == Approx(1.0));
  CHECK(r.t_fp == Approx(2.0));
  CHECK(r.q_wait == Approx(std::exp(-0.4)));
  CHECK(r.a_score == Approx(5.0 / 8.0 + 3.0 / 8.0 * std::exp(-0.4)));

  SECTION("beta scales the pollution: beta = 2 gives q_wait = exp(-2/10)") {
    const auto r2 = compute_ascore(gt, pred, {1.0, 2.0, 0.6});
    CHECK(r2.q_wait == Approx(std::exp(-0.2)));
  }
  SECTION("a wrong-skill prediction over the GT event earns nothing and pollutes") {
    const auto r3 = compute_ascore(gt, Track{10.0, {{"b", 0.0, 5.0}}});
    CHECK(r3.events[0].q == 0.0);
    CHECK_FALSE(r3.events[0].matched.has_value());
    CHECK(r3.t_fp == Approx(5.0));
    CHECK(r3.a_score == Approx(3.0 / 8.0 * std::exp(-1.0)));
  }
}

TEST_CASE("A-Score: T_wait = 0 fixes q_wait to 1 and the wait term to 0") {
  // T = 10, GT a [0, 5], b [5, 10]: T_wait = 0, Z = 10. Pred a [0, 4]: q_a = exp(-(0 + 1)/25),
  // q_b = 0. Pred c [5, 10] pollutes 5 s, but with no wait slice it cannot cost anything.
  const Track gt{10.0, {{"a", 0.0, 5.0}, {"b", 5.0, 10.0}}};
  const auto r = compute_ascore(gt, Track{10.0, {{"a", 0.0, 4.0}, {"c", 5.0, 10.0}}});
  CHECK(r.t_wait == 0.0);
  CHECK(r.z == Approx(10.0));
  CHECK(r.t_fp == Approx(5.0));
  CHECK(r.q_wait == 1.0);
  CHECK(r.wait_term == 0.0);
  CHECK(r.a_score == Approx(0.5 * std::exp(-1.0 / 25.0)));
}

TEST_CASE("A-Score: the best of several same-skill predictions is taken") {
  // GT a [10, 20], sigma = 10. Candidates [0, 5], [11, 19], [30, 40]: the middle one has
  // ds = de = 1 -> q = exp(-0.02). T = 50, T_wait = 40, Z = 10 + 24 = 34.
  // T_fp = 5 + 0 + 10 = 15 -> q_wait = exp(-15/40).
  const Track gt{50.0, {{"a", 10.0, 20.0}}};
  const Track pred{50.0, {{"a", 30.0, 40.0}, {"a", 0.0, 5.0}, {"a", 11.0, 19.0}}};
  const auto r = compute_ascore(gt, pred);
  CHECK(r.events[0].q == Approx(std::exp(-0.02)));
  CHECK(r.events[0].matched->start == 11.0);
  CHECK(r.t_fp == Approx(15.0));
  CHECK(r.a_score == Approx(10.0 / 34.0 * std::exp(-0.02) + 24.0 / 34.0 * std::exp(-15.0 / 40.0)));
}

TEST_CASE("A-Score: alpha widens the timing tolerance") {
  // GT a [0, 10], pred a [2, 10]: q = exp(-(2/(10 alpha))^2).
  const Track gt{20.0, {{"a", 0.0, 10.0}}};
  const Track pred{20.0, {{"a", 2.0, 10.0}}};
  CHECK(compute_ascore(gt, pred, {1.0, 1.0, 0.6}).events[0].q == Approx(std::exp(-0.04)));
  CHECK(compute_ascore(gt, pred, {2.0, 1.0, 0.6}).events[0].q == Approx(std::exp(-0.01)));
}

TEST_CASE("A-Score: predictions are clipped to [0, T] and same-skill touching intervals merged") {
  // Pred a [-2, 3] and a [3, 5] -> one interval [0, 5] equal to the GT: q = 1, T_fp = 0.
  // Pred b [8, 14] clipped to [8, 10] -> T_fp = 2.
  const Track gt{10.0, {{"a", 0.0, 5.0}}};
  const auto r = compute_ascore(gt, Track{10.0, {{"a", -2.0, 3.0}, {"a", 3.0, 5.0}, {"b", 8.0, 14.0}}});
  CHECK(r.events[0].q == Approx(1.0));
  CHECK(r.t_fp == Approx(2.0));
  const Track normalized = normalize_predictions(Track{10.0, {{"a", -2.0, 3.0}, {"a", 3.0, 5.0}, {"b", 8.0, 14.0}}}, 10.0);
  REQUIRE(normalized.events.size() == 2);
  CHECK(normalized.events[0] == Event{"a", 0.0, 5.0});
  CHECK(normalized.events[1] == Event{"b", 8.0, 10.0});
}

TEST_CASE("A-Score: oracle scores 1 and silence scores exactly the wait mass") {
  const Track gt{60.0, {{"a", 5.0, 15.0}, {"b", 20.0, 30.0}, {"a", 40.0, 45.0}}};
  CHECK(compute_ascore(gt, gt).a_score == Approx(1.0));
  // sum L = 25, T_wait = 35, Z = 25 + 21 = 46 -> silent = 21/46.
  CHECK(compute_ascore(gt, Track{60.0, {}}).a_score == Approx(21.0 / 46.0));
}

TEST_CASE("A-Score: invalid parameters and unscorable ground truth are refused") {
  const Track gt{10.0, {{"a", 0.0, 5.0}}};
  CHECK_THROWS_WITH(compute_ascore(gt, gt, {0.0, 1.0, 0.6}), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(compute_ascore(gt, gt, {1.0, -1.0, 0.6}), Catch::Contains("beta"));
  CHECK_THROWS_WITH(compute_ascore(gt, gt, {1.0, 1.0, -0.1}), Catch::Contains("wait weight"));
  CHECK_THROWS_WITH(compute_ascore(Track{10.0, {}}, gt, {1.0, 1.0, 0.0}), Catch::Contains("Z = 0"));
  CHECK_THROWS_WITH(compute_ascore(Track{10.0, {{"a", 0.0, 8.0}, {"b", 1.0, 9.0}}}, gt),
                    Catch::Contains("more than the duration"));
}
