// Target (issue #20): the separation distance per cycle with 33 keypoints < 20 us. One
// SeparationMonitor::update is what the prog executor does every control period: the arm's
// capsules from the joints (forward kinematics), 33 x 8 point-capsule distances, the robot's
// speed toward the closest keypoint (two more capsule sets), S_p and the command.
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "aura/action/separation.hpp"

using namespace aura::action;

namespace {

SeparationParams params() {
  SeparationParams p;
  p.human_speed_mps = 1.6;
  p.reaction_time_s = 0.1;
  p.stopping_time_s = 0.3;
  p.stopping_distance_m = 0.15;
  p.intrusion_m = 0.05;
  p.human_uncertainty_m = 0.1;
  p.robot_uncertainty_m = 0.02;
  p.warning_margin_m = 0.5;
  p.min_speed_fraction = 0.1;
  p.fraction_step = 0.05;
  p.resume_margin_m = 0.1;
  p.auto_resume = true;
  p.max_keypoint_age_s = 0.5;
  return p;
}

// A person's 33 landmarks scattered over a body-sized box 0.3 to 1.5 m in front of the arm.
std::array<Eigen::Vector3d, kMaxKeypoints> body(std::mt19937& rng) {
  std::uniform_real_distribution<double> x(-1.5, -0.3), y(-0.4, 0.4), z(-0.2, 1.0);
  std::array<Eigen::Vector3d, kMaxKeypoints> points;
  for (auto& p : points) p = {x(rng), y(rng), z(rng)};
  return points;
}

void BM_SeparationUpdate33(benchmark::State& state) {
  std::mt19937 rng(7);
  SeparationMonitor monitor(params());
  const auto points = body(rng);
  Joints q, qd;
  q << 0.3, -1.2, 1.4, -1.77, -1.5708, 0.3;
  qd << 0.4, -0.3, 0.5, 0.2, 0.1, 0.6;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.008;
    q += 0.008 * qd;
    const SeparationCommand& c = monitor.update({t, points, t, q, qd});
    benchmark::DoNotOptimize(c.fraction);
  }
}
BENCHMARK(BM_SeparationUpdate33);

void BM_ClosestApproach33(benchmark::State& state) {
  std::mt19937 rng(7);
  const auto points = body(rng);
  Joints q;
  q << 0.3, -1.2, 1.4, -1.77, -1.5708, 0.3;
  for (auto _ : state) {
    const ArmCapsules arm = ur5::capsules(q, {});
    benchmark::DoNotOptimize(closest_approach(points, arm));
  }
}
BENCHMARK(BM_ClosestApproach33);

}  // namespace
