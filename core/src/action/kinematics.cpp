#include "aura/action/kinematics.hpp"

#include <cmath>
#include <numbers>

namespace aura::action {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::array<double, 6> kD{ur5::d1, 0.0, 0.0, ur5::d4, ur5::d5, ur5::d6};
constexpr std::array<double, 6> kA{0.0, ur5::a2, ur5::a3, 0.0, 0.0, 0.0};
constexpr std::array<double, 6> kAlpha{kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};

// One standard DH link transform: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Isometry3d link(int i, double theta) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(kAlpha[i]), sa = std::sin(kAlpha[i]);
  Eigen::Isometry3d t;
  t.matrix() << ct, -st * ca, st * sa, kA[i] * ct,  //
      st, ct * ca, -ct * sa, kA[i] * st,             //
      0.0, sa, ca, kD[i],                            //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

double clamp_unit(double v) { return v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v); }

constexpr double kReachSlack = 1e-9;

}  // namespace

Eigen::Isometry3d to_isometry(const Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = pose.orientation.normalized().toRotationMatrix();
  t.translation() = pose.position;
  return t;
}

Pose to_pose(const Eigen::Isometry3d& transform) {
  Pose p;
  p.position = transform.translation();
  p.orientation = Eigen::Quaterniond(transform.linear()).normalized();
  if (p.orientation.w() < 0) p.orientation.coeffs() *= -1.0;
  return p;
}

bool JointLimits::contains(const Joints& q, double tolerance) const {
  for (int i = 0; i < 6; ++i)
    if (q[i] < lower[i] - tolerance || q[i] > upper[i] + tolerance) return false;
  return true;
}

JointLimits JointLimits::ur5() {
  JointLimits l;
  l.lower = Joints::Constant(-2 * kPi);
  l.upper = Joints::Constant(2 * kPi);
  l.max_velocity = Joints::Constant(1.05);
  l.max_acceleration = Joints::Constant(1.4);
  return l;
}

namespace ur5 {

double wrap_angle(double angle) {
  double a = std::remainder(angle, 2 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

Eigen::Isometry3d forward(const Joints& q) {
  Eigen::Isometry3d t = link(0, q[0]);
  for (int i = 1; i < 6; ++i) t = t * link(i, q[i]);
  return t;
}

std::array<Eigen::Isometry3d, 7> joint_frames(const Joints& q) {
  std::array<Eigen::Isometry3d, 7> frames;
  frames[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) frames[i + 1] = frames[i] * link(i, q[i]);
  return frames;
}

Jacobian jacobian(const Joints& q) {
  std::array<Eigen::Vector3d, 6> z, o;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    z[i] = t.linear().col(2);
    o[i] = t.translation();
    t = t * link(i, q[i]);
  }
  const Eigen::Vector3d tip = t.translation();
  Jacobian j;
  for (int i = 0; i < 6; ++i) {
    j.block<3, 1>(0, i) = z[i].cross(tip - o[i]);
    j.block<3, 1>(3, i) = z[i];
  }
  return j;
}

Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = to.translation() - from.translation();
  const Eigen::AngleAxisd aa(to.linear() * from.linear().transpose());
  e.tail<3>() = aa.axis() * aa.angle();
  return e;
}

namespace {

// Wrist centre (origin of frame 5) of a flange pose.
Eigen::Vector3d wrist_centre(const Eigen::Isometry3d& t) {
  return t.translation() - d6 * t.linear().col(2);
}

}  // namespace

int branch_of(const Joints& q) {
  const Eigen::Vector3d p05 = wrist_centre(forward(q));
  const double phi = std::atan2(p05.y(), p05.x());
  int branch = 0;
  if (std::cos(q[0] - phi) < 0) branch |= 1;
  if (std::sin(q[4]) < 0) branch |= 2;
  if (std::sin(q[2]) < 0) branch |= 4;
  return branch;
}

IkSolutions analytic_ik(const Eigen::Isometry3d& target) {
  IkSolutions out;
  const Eigen::Vector3d p06 = target.translation();
  const Eigen::Vector3d x6 = target.linear().col(0);
  const Eigen::Vector3d y6 = target.linear().col(1);
  const Eigen::Vector3d p05 = wrist_centre(target);
  const double r = std::hypot(p05.x(), p05.y());
  if (r < d4 - kReachSlack) return out;
  const double phi = std::atan2(p05.y(), p05.x());
  const double offset = std::asin(clamp_unit(d4 / r));
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double q1 = shoulder == 0 ? phi + offset : phi + kPi - offset;
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    // z1 = (s1, -c1, 0) is the common axis of joints 2, 3 and 4.
    const double c5 = (p06.x() * s1 - p06.y() * c1 - d4) / d6;
    if (std::abs(c5) > 1.0 + kReachSlack) continue;
    for (int wrist = 0; wrist < 2; ++wrist) {
      const double q5 = wrist == 0 ? std::acos(clamp_unit(c5)) : -std::acos(clamp_unit(c5));
      const double s5 = std::sin(q5);
      double q6 = 0.0;  // wrist singular (s5 = 0): joint 6 is free, keep it at zero
      if (std::abs(s5) > 1e-12) {
        const double x_z1 = x6.x() * s1 - x6.y() * c1;
        const double y_z1 = y6.x() * s1 - y6.y() * c1;
        q6 = std::atan2(-y_z1 / s5, x_z1 / s5);
      }
      const Eigen::Isometry3d t14 =
          link(0, q1).inverse() * target * link(5, q6).inverse() * link(4, q5).inverse();
      const double px = t14.translation().x(), py = t14.translation().y();
      const double c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2 * a2 * a3);
      if (std::abs(c3) > 1.0 + kReachSlack) continue;
      for (int elbow = 0; elbow < 2; ++elbow) {
        const double q3 = elbow == 0 ? std::acos(clamp_unit(c3)) : -std::acos(clamp_unit(c3));
        const double q2 =
            std::atan2(py, px) - std::atan2(a3 * std::sin(q3), a2 + a3 * std::cos(q3));
        const double psi = std::atan2(t14.linear()(1, 0), t14.linear()(0, 0));
        const double q4 = psi - q2 - q3;
        IkSolution& s = out.solutions[static_cast<std::size_t>(out.count++)];
        s.q << wrap_angle(q1), wrap_angle(q2), wrap_angle(q3), wrap_angle(q4), wrap_angle(q5),
            wrap_angle(q6);
        s.branch = shoulder | (wrist << 1) | (elbow << 2);
      }
    }
  }
  return out;
}

std::optional<Joints> solution_on_branch(const Eigen::Isometry3d& target, int branch) {
  for (const IkSolution& s : analytic_ik(target))
    if (s.branch == branch) return s.q;
  return std::nullopt;
}

std::optional<Joints> closest_solution(const Eigen::Isometry3d& target, const Joints& q_ref,
                                       const JointLimits& limits) {
  std::optional<Joints> best;
  double best_distance = 0.0;
  for (const IkSolution& s : analytic_ik(target)) {
    Joints q = s.q;
    // Each joint independently: the 2*pi-equivalent angle nearest the reference.
    for (int i = 0; i < 6; ++i) {
      q[i] = q_ref[i] + wrap_angle(q[i] - q_ref[i]);
      if (q[i] > limits.upper[i]) q[i] -= 2 * kPi;
      if (q[i] < limits.lower[i]) q[i] += 2 * kPi;
    }
    if (!limits.contains(q)) continue;
    const double distance = (q - q_ref).squaredNorm();
    if (!best || distance < best_distance) {
      best = q;
      best_distance = distance;
    }
  }
  return best;
}

RegularizedIkResult regularized_ik(const Eigen::Isometry3d& target, const Joints& q_ref,
                                   const RegularizedIkOptions& options) {
  RegularizedIkResult result;
  Joints q = q_ref;
  const Jacobian identity = Jacobian::Identity();
  auto step = [&](double lambda) {
    const Eigen::Matrix<double, 6, 1> e = pose_error(forward(q), target);
    const Jacobian j = jacobian(q);
    const Eigen::Matrix<double, 6, 1> gradient = j.transpose() * e - lambda * (q - q_ref);
    const Jacobian h = j.transpose() * j + (lambda + options.damping) * identity;
    Joints dq = h.ldlt().solve(gradient);
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > options.max_step) dq *= options.max_step / largest;
    q += dq;
    ++result.iterations;
    return dq.cwiseAbs().maxCoeff();
  };
  // Eq. 8: the regularized objective, minimized from the reference.
  for (int i = 0; i < options.max_iterations; ++i)
    if (step(options.lambda) < 1e-10) break;
  // Polish: the regularizer biases the pose by O(lambda); a few Gauss-Newton steps from the
  // regularized minimizer reach the exact pose on the same branch.
  for (int i = 0; i < options.max_iterations; ++i) {
    const Eigen::Matrix<double, 6, 1> e = pose_error(forward(q), target);
    if (e.head<3>().norm() < options.position_tolerance * 0.01 &&
        e.tail<3>().norm() < options.orientation_tolerance * 0.01)
      break;
    if (step(0.0) < 1e-13) break;
  }
  const Eigen::Matrix<double, 6, 1> e = pose_error(forward(q), target);
  result.q = q;
  result.position_error = e.head<3>().norm();
  result.orientation_error = e.tail<3>().norm();
  result.converged = result.position_error <= options.position_tolerance &&
                     result.orientation_error <= options.orientation_tolerance;
  return result;
}

}  // namespace ur5
}  // namespace aura::action
