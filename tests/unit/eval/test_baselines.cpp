// Baseline metrics on cases small enough to work out by hand.
#include <catch2/catch.hpp>

#include "aura/eval/baselines.hpp"

using namespace aura::eval;

TEST_CASE("Baselines: event matching, mIoU, mAcc, P_agree, segmental F1 and edit by hand") {
  // GT a [10,20], b [40,50]. Pred a [12,22], a [25,30], c [56,60].
  // Candidate pairs (|ds| <= 15): (GT a, a@12) 2, (GT a, a@25) 15, (GT b, a@25) 15.
  // Greedy: GT a <- a@12, GT b <- a@25 (15 s is inside the tolerance); c@56 is 16 s late.
  const Track gt{100.0, {{"a", 10.0, 20.0}, {"b", 40.0, 50.0}}};
  const Track pred{100.0, {{"a", 12.0, 22.0}, {"a", 25.0, 30.0}, {"c", 56.0, 60.0}}};
  const Baselines b = compute_baselines(gt, pred);
  CHECK(b.event.tp == 2);
  CHECK(b.event.fp == 1);
  CHECK(b.event.fn == 0);
  CHECK(b.event_f1 == Approx(0.8));
  CHECK(b.miou == Approx((8.0 / 12.0 + 0.0) / 2.0));  // IoU 2/3 and 0
  CHECK(b.macc == Approx(0.5));                       // a=a, b!=a
  // Agreement: WAIT [0,10] 10 + a [12,20] 8 + WAIT [22,25] 3 + [30,40] 10 + [50,56] 6 + [60,100] 40.
  CHECK(b.p_agree == Approx(0.77));
  // Segments: pred a@12 hits GT a (IoU 2/3); a@25 and c@56 are false positives; GT b is missed.
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(b.segmental[k].tp == 1);
    CHECK(b.segmental[k].fp == 2);
    CHECK(b.segmental[k].fn == 1);
    CHECK(b.f1_at[k] == Approx(0.4));
  }
  // Labels [a, a, c] vs [a, b]: one substitution and one deletion -> 1 - 2/3.
  CHECK(b.edit == Approx(1.0 / 3.0));
}

TEST_CASE("Baselines: matching is one-to-one and the tolerance is inclusive") {
  const Track gt{100.0, {{"a", 20.0, 30.0}}};
  const Baselines two = compute_baselines(gt, Track{100.0, {{"a", 21.0, 29.0}, {"b", 22.0, 30.0}}});
  CHECK(two.event.tp == 1);
  CHECK(two.event.fp == 1);
  CHECK(two.macc == 1.0);  // the closer start (21) wins
  CHECK(compute_baselines(gt, Track{100.0, {{"a", 35.0, 40.0}}}).event.tp == 1);
  CHECK(compute_baselines(gt, Track{100.0, {{"a", 35.5, 40.0}}}).event.tp == 0);
  CHECK(compute_baselines(gt, Track{100.0, {{"a", 35.5, 40.0}}}, 16.0).event.tp == 1);
}

TEST_CASE("Baselines: IoU thresholds of the segmental F1") {
  // GT a [0,10], pred a [0,4]: IoU 0.4 -> a hit at 10 % and 25 %, a miss at 50 %.
  const Baselines b = compute_baselines(Track{20.0, {{"a", 0.0, 10.0}}}, Track{20.0, {{"a", 0.0, 4.0}}});
  CHECK(b.f1_at[0] == Approx(1.0));
  CHECK(b.f1_at[1] == Approx(1.0));
  CHECK(b.f1_at[2] == Approx(0.0));
  CHECK(b.segmental[2].fp == 1);
  CHECK(b.segmental[2].fn == 1);
  CHECK(b.edit == 1.0);
}

TEST_CASE("Baselines: a segment already hit cannot be hit again") {
  // GT a [0,10]; preds a [0,4] and a [5,10] (two segments, a WAIT gap between them).
  const Baselines b = compute_baselines(Track{20.0, {{"a", 0.0, 10.0}}}, Track{20.0, {{"a", 0.0, 4.0}, {"a", 5.0, 10.0}}});
  CHECK(b.segmental[0].tp == 1);
  CHECK(b.segmental[0].fp == 1);
  CHECK(b.edit == Approx(0.5));  // [a, a] vs [a]
}

TEST_CASE("Baselines: empty tracks") {
  const Baselines nothing = compute_baselines(Track{10.0, {}}, Track{10.0, {}});
  CHECK(nothing.event_f1 == 1.0);
  CHECK(nothing.p_agree == 1.0);
  CHECK(nothing.edit == 1.0);
  CHECK(nothing.f1_at[1] == 1.0);
  const Baselines silent = compute_baselines(Track{10.0, {{"a", 2.0, 6.0}}}, Track{10.0, {}});
  CHECK(silent.event_f1 == 0.0);
  CHECK(silent.miou == 0.0);
  CHECK(silent.macc == 0.0);
  CHECK(silent.p_agree == Approx(0.6));
  CHECK(silent.edit == 0.0);
}

TEST_CASE("Label timeline: the interval that started last is active") {
  const auto segments = label_timeline(Track{12.0, {{"a", 0.0, 10.0}, {"b", 5.0, 8.0}}}, 12.0);
  REQUIRE(segments.size() == 4);
  CHECK((segments[0].label == "a" && segments[0].start == 0.0 && segments[0].end == 5.0));
  CHECK((segments[1].label == "b" && segments[1].end == 8.0));
  CHECK((segments[2].label == "a" && segments[2].end == 10.0));
  CHECK((segments[3].label == kWaitLabel && segments[3].end == 12.0));
}
