// Speed and separation monitoring (aura/action/separation.hpp). Every expected number is
// derived by hand in the comments from the UR5's DH parameters and the arm model's radii.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "aura/action/separation.hpp"

using namespace aura::action;

namespace {

// At q = 0 (standard DH) frame 1 sits at (0, 0, d1) with its z axis along -y (alpha1 =
// pi/2), so the upper arm's capsule runs from the shoulder offset (0, -0.13585, d1) to
// (a2, -0.13585, d1) = (-0.425, -0.13585, 0.089159), radius 0.060.
constexpr double kSide = -0.13585;

// A point straight above the upper arm's axis at x = -0.3, `d` m from its surface. Above
// x = -0.3 the upper arm is nearer than the base (its top (0, 0, d1) is 0.33 m away
// sideways, radius 0.075), the shoulder (end (0, kSide, d1), 0.3 m away, radius 0.065)
// and the forearm (start (-0.425, -0.016, d1), 0.17 m away, radius 0.05): e.g. for d = 1.5,
// base sqrt(0.3^2 + 0.136^2 + 1.56^2) - 0.075 = 1.519, shoulder sqrt(0.09 + 1.56^2) -
// 0.065 = 1.524, forearm sqrt(0.125^2 + 0.12^2 + 1.56^2) - 0.05 = 1.520, all > 1.5.
Eigen::Vector3d above_upper_arm(double d) { return {-0.3, kSide, ur5::d1 + 0.060 + d}; }

SeparationParams params() {
  SeparationParams p;
  p.human_speed_mps = 1.6;
  p.reaction_time_s = 0.1;
  p.stopping_time_s = 0.2;
  p.stopping_distance_m = 0.05;
  p.intrusion_m = 0.0;
  p.human_uncertainty_m = 0.05;
  p.robot_uncertainty_m = 0.0;
  p.warning_margin_m = 0.5;
  p.min_speed_fraction = 0.2;
  p.fraction_step = 0.1;
  p.resume_margin_m = 0.1;
  p.auto_resume = true;
  p.max_keypoint_age_s = 0.5;
  p.when_unobserved = Unobserved::stop;
  return p;
}

struct Feed {
  SeparationMonitor monitor;
  double t = 10.0;
  std::array<Eigen::Vector3d, 1> point{};
  const SeparationCommand& at(double d) {
    point[0] = above_upper_arm(d);
    t += 0.1;
    return monitor.update({t, point, t, Joints::Zero(), Joints::Zero()});
  }
};

}  // namespace

TEST_CASE("the protective separation distance adds ISO/TS 15066's terms") {
  SeparationParams p = params();
  p.reaction_time_s = 0.1;
  p.stopping_time_s = 0.3;
  p.stopping_distance_m = 0.1;
  p.intrusion_m = 0.05;
  p.human_uncertainty_m = 0.1;
  p.robot_uncertainty_m = 0.02;
  // 1.6 * (0.1 + 0.3) = 0.64; + 0.5 * 0.1 = 0.05; + 0.1 + 0.05 + 0.1 + 0.02 = 0.96
  CHECK(protective_distance(p, 0.5) == Approx(0.96));
  // A robot moving away adds nothing: 0.64 + 0.27 = 0.91
  CHECK(protective_distance(p, -0.4) == Approx(0.91));
}

TEST_CASE("the closest approach finds the keypoint and the link, with the distance to the surface") {
  const ArmCapsules arm = ur5::capsules(Joints::Zero(), ToolVolume{});
  // 0.5 m above the upper arm's axis at x = -0.2: 0.5 - 0.06 = 0.44 from its surface, at
  // parameter 0.2 / 0.425 = 0.470588 along it; a second keypoint far away does not count.
  const std::array<Eigen::Vector3d, 2> points{Eigen::Vector3d(3.0, 3.0, 3.0),
                                              Eigen::Vector3d(-0.2, kSide, ur5::d1 + 0.5)};
  const auto c = closest_approach(points, arm);
  REQUIRE(c);
  CHECK(c->keypoint == 1);
  CHECK(c->link == ArmLink::upper_arm);
  CHECK(c->distance == Approx(0.44));
  CHECK(c->along == Approx(0.2 / 0.425));
  CHECK_FALSE(closest_approach({}, arm));
}

TEST_CASE("the robot's speed toward the person is its closest point's velocity along the line to them") {
  // Base joint at 1 rad/s about z: the upper arm's point p = (-0.2, kSide, d1) moves with
  // w x p = (0, 0, 1) x (-0.2, -0.13585, 0.089) = (0.13585, -0.2, 0), |v| = 0.241783 m/s.
  Joints qd = Joints::Zero();
  qd[0] = 1.0;
  const ClosestApproach at{0.3, 0, ArmLink::upper_arm, 0.2 / 0.425};
  const Eigen::Vector3d p(-0.2, kSide, ur5::d1);
  const Eigen::Vector3d v(0.13585, -0.2, 0.0);
  CHECK(speed_toward(at, p + 0.4 * v.normalized(), Joints::Zero(), qd, {}) == Approx(0.241783).epsilon(1e-4));
  // Straight above the point the motion is sideways: nothing toward the person.
  CHECK(speed_toward(at, p + Eigen::Vector3d(0, 0, 0.4), Joints::Zero(), qd, {}) == Approx(0.0).margin(1e-6));
  // Behind it, moving away: 0, not negative.
  CHECK(speed_toward(at, p - 0.4 * v.normalized(), Joints::Zero(), qd, {}) == 0.0);
}

TEST_CASE("a moving arm enlarges the protective distance by v_r T_r") {
  SeparationMonitor monitor(params());
  // Base at 1 rad/s; the keypoint 0.46 m from the upper arm's axis at x = -0.3, straight
  // out along -y: p = (-0.3, kSide, d1) moves with w x p = (0.13585, -0.3, 0), of which
  // 0.3 m/s toward the keypoint. Its distance is 0.46 - 0.06 = 0.40 (the shoulder's end
  // (0, kSide, d1) is sqrt(0.3^2 + 0.46^2) - 0.065 = 0.484 away). S_p = 1.6 * 0.3 + 0.3 *
  // 0.1 + 0.05 + 0.05 = 0.61, the warning distance 1.11.
  Joints qd = Joints::Zero();
  qd[0] = 1.0;
  const std::array<Eigen::Vector3d, 1> point{Eigen::Vector3d(-0.3, kSide - 0.46, ur5::d1)};
  const auto& c = monitor.update({1.0, point, 1.0, Joints::Zero(), qd});
  REQUIRE(c.closest);
  CHECK(c.closest->link == ArmLink::upper_arm);
  CHECK(c.closest->distance == Approx(0.40));
  CHECK(c.robot_speed_mps == Approx(0.3).epsilon(1e-4));
  CHECK(c.protective_distance_m == Approx(0.61).epsilon(1e-4));
  CHECK(c.warning_distance_m == Approx(1.11).epsilon(1e-4));
  CHECK(c.mode == SeparationMode::protective_stop);  // 0.40 < 0.61
}

TEST_CASE("the speed is scaled inside the warning distance, stopped inside the protective one, and resumes with hysteresis") {
  // Arm at rest: S_p = 1.6 * (0.1 + 0.2) + 0 + 0.05 + 0 + 0.05 + 0 = 0.58 m; the warning
  // distance 0.58 + 0.5 = 1.08 m; resume beyond 0.58 + 0.1 = 0.68 m.
  Feed f{SeparationMonitor(params())};
  auto c = f.at(1.5);
  CHECK(c.mode == SeparationMode::full_speed);
  CHECK(c.fraction == 1.0);
  CHECK_FALSE(c.changed);
  CHECK(c.protective_distance_m == Approx(0.58));
  CHECK(c.closest->distance == Approx(1.5));
  // d = 0.83: 0.2 + 0.8 * (0.83 - 0.58) / 0.5 = 0.6
  c = f.at(0.83);
  CHECK(c.mode == SeparationMode::reduced);
  CHECK(c.fraction == Approx(0.6));
  CHECK(c.changed);
  // d = 0.7: 0.2 + 0.8 * 0.12 / 0.5 = 0.392, rounded down to the step 0.1: 0.3
  c = f.at(0.7);
  CHECK(c.fraction == Approx(0.3));
  // d = 0.6: 0.2 + 0.8 * 0.02 / 0.5 = 0.232 -> 0.2 (the minimum)
  c = f.at(0.6);
  CHECK(c.fraction == Approx(0.2));
  c = f.at(0.6);
  CHECK_FALSE(c.changed);
  // d = 0.5 < 0.58: protective stop
  c = f.at(0.5);
  CHECK(c.mode == SeparationMode::protective_stop);
  CHECK(c.fraction == 0.0);
  CHECK(c.changed);
  // d = 0.65 is beyond S_p but within the resume distance 0.68: still stopped
  c = f.at(0.65);
  CHECK(c.mode == SeparationMode::protective_stop);
  CHECK_FALSE(c.changed);
  // d = 0.7 >= 0.68: resumes by itself at 0.3
  c = f.at(0.7);
  CHECK(c.mode == SeparationMode::reduced);
  CHECK(c.fraction == Approx(0.3));
  CHECK(c.changed);
  c = f.at(2.0);
  CHECK(c.mode == SeparationMode::full_speed);
}

TEST_CASE("the fraction falls at once but rises only half a step past its boundary") {
  // With S_p 0.58 and the band 0.5 wide, a raw fraction r is at d = 0.58 + (r - 0.2) * 0.625.
  Feed f{SeparationMonitor(params())};
  const auto at_raw = [&](double r) -> const SeparationCommand& { return f.at(0.58 + (r - 0.2) * 0.625); };
  CHECK(at_raw(0.61).fraction == Approx(0.6));
  CHECK(at_raw(0.59).fraction == Approx(0.5));  // down: at once
  CHECK(at_raw(0.62).fraction == Approx(0.5));  // up to 0.6 needs 0.65
  CHECK_FALSE(f.monitor.last().changed);
  CHECK(at_raw(0.66).fraction == Approx(0.6));
  CHECK(at_raw(0.96).fraction == Approx(0.9));
  CHECK(at_raw(1.02).mode == SeparationMode::reduced);  // beyond the warning distance, not yet 1.05
  CHECK(f.monitor.last().fraction == Approx(0.9));
  CHECK(at_raw(1.06).mode == SeparationMode::full_speed);
}

TEST_CASE("without auto_resume a stop holds until an operator clears it, and clearing needs the person gone") {
  SeparationParams p = params();
  p.auto_resume = false;
  Feed f{SeparationMonitor(p)};
  CHECK(f.at(0.3).mode == SeparationMode::protective_stop);
  CHECK(f.monitor.latched());
  CHECK_FALSE(f.monitor.clear());  // still at 0.3 m
  CHECK(f.at(2.0).mode == SeparationMode::protective_stop);
  CHECK(f.monitor.clear());
  CHECK(f.at(2.0).mode == SeparationMode::full_speed);
}

TEST_CASE("missing or stale keypoints do what when_unobserved says; an empty list means nobody is seen") {
  SeparationParams p = params();
  SeparationMonitor stop(p);
  CHECK(stop.update({1.0, {}, std::nullopt, Joints::Zero(), Joints::Zero()}).mode == SeparationMode::protective_stop);
  const std::array<Eigen::Vector3d, 1> far{above_upper_arm(2.0)};
  // Seen 0.6 s ago, older than max_keypoint_age_s 0.5: unobserved, still stopped.
  CHECK(stop.update({2.0, far, 1.4, Joints::Zero(), Joints::Zero()}).mode == SeparationMode::protective_stop);
  CHECK_FALSE(stop.last().observed);
  CHECK(stop.update({2.0, far, 1.6, Joints::Zero(), Joints::Zero()}).mode == SeparationMode::full_speed);
  CHECK(stop.update({2.1, {}, 2.1, Joints::Zero(), Joints::Zero()}).reason == "nobody seen");

  p.when_unobserved = Unobserved::full_speed;
  SeparationMonitor go(p);
  CHECK(go.update({1.0, {}, std::nullopt, Joints::Zero(), Joints::Zero()}).mode == SeparationMode::full_speed);
}

TEST_CASE("bad separation parameters are refused naming the field, what was found and what was expected") {
  SeparationParams p = params();
  p.reaction_time_s = 0.0;
  p.min_speed_fraction = 1.5;
  p.warning_margin_m = std::nan("");
  const auto problems = check(p);
  REQUIRE(problems.size() == 3);
  CHECK(problems[0] == "reaction_time_s: found 0.0, expected a time > 0 s");
  CHECK(problems[1] == "warning_margin_m: found a non-finite number, expected a distance > 0 m");
  CHECK(problems[2] == "min_speed_fraction: found 1.5, expected a fraction in (0, 1]");
  CHECK_THROWS_WITH(SeparationMonitor(p), Catch::Contains("reaction_time_s: found 0.0"));
}
