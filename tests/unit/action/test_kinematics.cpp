#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "aura/action/kinematics.hpp"

using namespace aura::action;
using aura::action::ur5::wrap_angle;

namespace {

Joints random_joints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  Joints q;
  for (int i = 0; i < 6; ++i) q[i] = angle(rng);
  return q;
}

// Away from the three UR5 singularities, where a branch is well defined.
bool well_conditioned(const Joints& q, double margin = 0.1) {
  if (std::abs(std::sin(q[4])) < margin || std::abs(std::sin(q[2])) < margin) return false;
  const Eigen::Isometry3d t = ur5::forward(q);
  const Eigen::Vector3d wrist = t.translation() - ur5::d6 * t.linear().col(2);
  return std::hypot(wrist.x(), wrist.y()) > ur5::d4 + 0.05;
}

double joint_distance_mod_2pi(const Joints& a, const Joints& b) {
  double worst = 0.0;
  for (int i = 0; i < 6; ++i) worst = std::max(worst, std::abs(wrap_angle(a[i] - b[i])));
  return worst;
}

double pose_distance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return ur5::pose_error(a, b).norm();
}

}  // namespace

TEST_CASE("forward kinematics matches the UR5 home and zero configurations") {
  // All zeros: the arm lies stretched along -x (a2, a3 negative), flange offset by d4, d6.
  const Eigen::Isometry3d t = ur5::forward(Joints::Zero());
  CHECK(t.translation().x() == Approx(ur5::a2 + ur5::a3).margin(1e-12));
  CHECK(t.translation().y() == Approx(-(ur5::d4 + ur5::d6)).margin(1e-12));
  CHECK(t.translation().z() == Approx(ur5::d1 - ur5::d5).margin(1e-12));
  // Upright: q2 = -pi/2 lifts the arm straight up.
  Joints up;
  up << 0, -std::numbers::pi / 2, 0, -std::numbers::pi / 2, 0, 0;
  const Eigen::Isometry3d u = ur5::forward(up);
  CHECK(u.translation().z() == Approx(ur5::d1 - ur5::a2 - ur5::a3 + ur5::d5).margin(1e-12));
}

TEST_CASE("the Jacobian matches finite differences of forward kinematics") {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Joints q = random_joints(rng);
    const Jacobian j = ur5::jacobian(q);
    const double h = 1e-7;
    for (int i = 0; i < 6; ++i) {
      Joints qp = q;
      qp[i] += h;
      const Eigen::Matrix<double, 6, 1> numeric = ur5::pose_error(ur5::forward(q), ur5::forward(qp)) / h;
      REQUIRE((numeric - j.col(i)).norm() < 1e-5);
    }
  }
}

TEST_CASE("analytic IK of FK(q) recovers q on its branch, over thousands of random q") {
  std::mt19937_64 rng(42);
  int tested = 0, complete = 0;
  for (int n = 0; n < 5000; ++n) {
    const Joints q = random_joints(rng);
    if (!well_conditioned(q)) continue;
    ++tested;
    const Eigen::Isometry3d t = ur5::forward(q);
    const ur5::IkSolutions all = ur5::analytic_ik(t);
    REQUIRE(all.count >= 1);
    if (all.count == 8) ++complete;
    for (const ur5::IkSolution& s : all) {
      REQUIRE(pose_distance(ur5::forward(s.q), t) < 1e-9);
      REQUIRE(ur5::branch_of(s.q) == s.branch);
    }
    const auto on_branch = ur5::solution_on_branch(t, ur5::branch_of(q));
    REQUIRE(on_branch);
    REQUIRE(joint_distance_mod_2pi(*on_branch, q) < 1e-8);
    const auto closest = ur5::closest_solution(t, q, JointLimits::ur5());
    REQUIRE(closest);
    REQUIRE((*closest - q).cwiseAbs().maxCoeff() < 1e-8);
  }
  CHECK(tested > 2000);
  CHECK(complete > tested / 2);  // most poses have all eight
}

TEST_CASE("analytic IK reports unreachable poses as no solution") {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 2.0, 0.0, 0.3;
  CHECK(ur5::analytic_ik(far).count == 0);
  CHECK_FALSE(ur5::closest_solution(far, Joints::Zero(), JointLimits::ur5()));
}

TEST_CASE("regularized IK (Eq. 8) reaches offset targets and stays on the reference's branch") {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> distance(0.01, 0.15);
  int tested = 0;
  for (int n = 0; n < 4000; ++n) {
    const Joints q_ref = random_joints(rng);
    // Reference and target clear of the singularities, where the branches stay apart.
    if (!well_conditioned(q_ref, 0.25)) continue;
    Eigen::Vector3d v(unit(rng), unit(rng), unit(rng));
    if (v.norm() < 0.1) continue;
    Eigen::Isometry3d target = ur5::forward(q_ref);
    target.translation() += distance(rng) * v.normalized();
    const int branch = ur5::branch_of(q_ref);
    const auto expected = ur5::solution_on_branch(target, branch);
    if (!expected) continue;  // the offset left the workspace of that branch
    // The target itself must be well conditioned for "same branch" to be meaningful.
    if (!well_conditioned(*expected, 0.25)) continue;
    ++tested;
    const ur5::RegularizedIkResult r = ur5::regularized_ik(target, q_ref);
    INFO("q_ref " << q_ref.transpose() << " got " << r.q.transpose() << " expected "
                  << expected->transpose() << " iterations " << r.iterations);
    REQUIRE(r.converged);
    REQUIRE(r.position_error < 1e-7);
    REQUIRE(ur5::branch_of(r.q) == branch);
    REQUIRE(joint_distance_mod_2pi(r.q, *expected) < 1e-6);
    // Short, predictable motion: no joint wraps around.
    REQUIRE((r.q - q_ref).cwiseAbs().maxCoeff() < std::numbers::pi);
  }
  CHECK(tested > 1000);
}

TEST_CASE("joint limits") {
  const JointLimits l = JointLimits::ur5();
  CHECK(l.contains(Joints::Constant(6.0)));
  CHECK_FALSE(l.contains(Joints::Constant(6.3)));
  Joints q = Joints::Zero();
  q[3] = -6.3;
  CHECK_FALSE(l.contains(q));
}
