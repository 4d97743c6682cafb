// Speed and separation monitoring (aura/action/separation.hpp).
#include "aura/action/separation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace aura::action {

namespace {

std::string number(double x) { return std::isfinite(x) ? nlohmann::json(x).dump() : std::string("a non-finite number"); }

void need(std::vector<std::string>& out, bool ok, const char* field, double found, const char* expected) {
  if (!ok) out.push_back(std::string(field) + ": found " + number(found) + ", expected " + expected);
}

// The point at parameter `t` of the capsule's axis.
Eigen::Vector3d point_at(const Capsule& c, double t) { return c.a + t * (c.b - c.a); }

}  // namespace

std::vector<std::string> check(const SeparationParams& p) {
  std::vector<std::string> out;
  const auto finite = [](double x) { return std::isfinite(x); };
  need(out, finite(p.human_speed_mps) && p.human_speed_mps >= 0, "human_speed_mps", p.human_speed_mps, "a speed >= 0 m/s");
  need(out, finite(p.reaction_time_s) && p.reaction_time_s > 0, "reaction_time_s", p.reaction_time_s, "a time > 0 s");
  need(out, finite(p.stopping_time_s) && p.stopping_time_s >= 0, "stopping_time_s", p.stopping_time_s, "a time >= 0 s");
  need(out, finite(p.stopping_distance_m) && p.stopping_distance_m >= 0, "stopping_distance_m", p.stopping_distance_m,
       "a distance >= 0 m");
  need(out, finite(p.intrusion_m) && p.intrusion_m >= 0, "intrusion_m", p.intrusion_m, "a distance >= 0 m");
  need(out, finite(p.human_uncertainty_m) && p.human_uncertainty_m >= 0, "human_uncertainty_m", p.human_uncertainty_m,
       "a distance >= 0 m");
  need(out, finite(p.robot_uncertainty_m) && p.robot_uncertainty_m >= 0, "robot_uncertainty_m", p.robot_uncertainty_m,
       "a distance >= 0 m");
  need(out, finite(p.warning_margin_m) && p.warning_margin_m > 0, "warning_margin_m", p.warning_margin_m, "a distance > 0 m");
  need(out, p.min_speed_fraction > 0 && p.min_speed_fraction <= 1, "min_speed_fraction", p.min_speed_fraction,
       "a fraction in (0, 1]");
  need(out, p.fraction_step > 0 && p.fraction_step <= 1 &&
                std::abs(1.0 / p.fraction_step - std::round(1.0 / p.fraction_step)) < 1e-6,
       "fraction_step", p.fraction_step, "a fraction in (0, 1] that divides 1 (0.05, 0.1, 0.25, ...)");
  need(out, finite(p.resume_margin_m) && p.resume_margin_m >= 0, "resume_margin_m", p.resume_margin_m, "a distance >= 0 m");
  need(out, finite(p.max_keypoint_age_s) && p.max_keypoint_age_s > 0, "max_keypoint_age_s", p.max_keypoint_age_s,
       "a time > 0 s");
  need(out, finite(p.tool.length) && p.tool.length >= 0, "tool/length_m", p.tool.length, "a length >= 0 m");
  need(out, finite(p.tool.radius) && p.tool.radius >= 0, "tool/radius_m", p.tool.radius, "a radius >= 0 m");
  return out;
}

double protective_distance(const SeparationParams& p, double robot_speed_mps) {
  const double human = p.human_speed_mps * (p.reaction_time_s + p.stopping_time_s);
  const double robot = std::max(0.0, robot_speed_mps) * p.reaction_time_s;
  return human + robot + p.stopping_distance_m + p.intrusion_m + p.human_uncertainty_m + p.robot_uncertainty_m;
}

double closest_parameter(const Eigen::Vector3d& point, const Capsule& capsule) {
  const Eigen::Vector3d ab = capsule.b - capsule.a;
  const double length_sq = ab.squaredNorm();
  return length_sq > 0.0 ? std::clamp((point - capsule.a).dot(ab) / length_sq, 0.0, 1.0) : 0.0;
}

std::optional<ClosestApproach> closest_approach(std::span<const Eigen::Vector3d> keypoints, const ArmCapsules& arm) {
  if (keypoints.empty()) return std::nullopt;
  ClosestApproach best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    for (std::size_t c = 0; c < arm.size(); ++c) {
      const double t = closest_parameter(keypoints[k], arm[c]);
      const double d = (keypoints[k] - point_at(arm[c], t)).norm() - arm[c].radius;
      if (d < best.distance) best = {d, k, static_cast<ArmLink>(c), t};
    }
  }
  return best;
}

double speed_toward(const ClosestApproach& approach, const Eigen::Vector3d& keypoint, const Joints& q, const Joints& qd,
                    const ToolVolume& tool) {
  // The velocity of the same material point (capsule, parameter): a central difference of
  // the exact kinematics over +-h/2 (error O(h^2) in the path's curvature).
  constexpr double h = 1e-3;
  const auto link = static_cast<std::size_t>(approach.link);
  const Eigen::Vector3d now = point_at(ur5::capsules(q, tool)[link], approach.along);
  const Eigen::Vector3d ahead = point_at(ur5::capsules(q + 0.5 * h * qd, tool)[link], approach.along);
  const Eigen::Vector3d behind = point_at(ur5::capsules(q - 0.5 * h * qd, tool)[link], approach.along);
  const Eigen::Vector3d velocity = (ahead - behind) / h;
  const Eigen::Vector3d toward = keypoint - now;
  const double norm = toward.norm();
  if (norm < 1e-9) return velocity.norm();
  return std::max(0.0, velocity.dot(toward / norm));
}

const char* to_string(SeparationMode mode) {
  switch (mode) {
    case SeparationMode::full_speed: return "full_speed";
    case SeparationMode::reduced: return "reduced";
    case SeparationMode::protective_stop: return "protective_stop";
  }
  return "?";
}

SeparationMonitor::SeparationMonitor(SeparationParams params) : params_(std::move(params)) {
  const auto problems = check(params_);
  if (!problems.empty()) {
    std::string m = "separation parameters:";
    for (const auto& p : problems) m += "\n  " + p;
    throw std::invalid_argument(m);
  }
}

const SeparationCommand& SeparationMonitor::update(const SeparationInput& in) {
  SeparationCommand c;
  c.observed = in.keypoints_t && in.t - *in.keypoints_t <= params_.max_keypoint_age_s;
  c.protective_distance_m = protective_distance(params_, 0.0);
  if (c.observed && !in.keypoints.empty()) {
    const ArmCapsules arm = ur5::capsules(in.q, params_.tool);
    c.closest = closest_approach(in.keypoints, arm);
    c.robot_speed_mps = speed_toward(*c.closest, in.keypoints[c.closest->keypoint], in.q, in.qd, params_.tool);
    // S_p takes the speed the arm has at full speed (the measured one over the fraction in
    // force): a slowed arm does not shrink S_p, so the fraction does not feed back on itself.
    // While stopped the arm brakes: S_p keeps the largest full speed seen since the stop, so
    // a resume is judged by the speed the arm will move at again.
    const bool was_stopped = last_.mode == SeparationMode::protective_stop;
    const double nominal = was_stopped ? std::max(held_speed_, c.robot_speed_mps) : c.robot_speed_mps / last_.fraction;
    held_speed_ = nominal;
    c.protective_distance_m = protective_distance(params_, nominal);
  }
  c.warning_distance_m = c.protective_distance_m + params_.warning_margin_m;

  // What this instant alone calls for.
  bool stop = false;
  if (!c.observed) {
    stop = params_.when_unobserved == Unobserved::stop;
    c.reason = stop ? "no fresh keypoints: stop (when_unobserved)" : "no fresh keypoints: full speed (when_unobserved)";
  } else if (!c.closest) {
    c.reason = "nobody seen";
  } else if (c.closest->distance < c.protective_distance_m) {
    stop = true;
    c.reason = "inside the protective separation distance";
  } else {
    // The band's linear fraction (above 1 beyond the warning distance), in steps.
    const double raw = params_.min_speed_fraction + (1.0 - params_.min_speed_fraction) *
                                                        (c.closest->distance - c.protective_distance_m) /
                                                        params_.warning_margin_m;
    // Whole steps, counted as integers so that the same step is always the same number.
    const double step = params_.fraction_step;
    const double top = std::floor(1.0 / step + 1e-9);
    double n = std::min(top, std::floor(raw / step + 1e-9));
    // Down at once; up only half a step past the boundary, so that a distance (and a robot
    // speed that follows the fraction) hovering at a boundary does not flip it every period.
    const double previous = std::floor(last_.fraction / step + 1e-9);
    if (n > previous && last_.mode != SeparationMode::protective_stop && raw < (n + 0.5) * step)
      n = std::max(previous, n - 1.0);
    c.fraction = n >= top ? 1.0 : std::clamp(n * step, params_.min_speed_fraction, 1.0);
    c.mode = c.fraction < 1.0 ? SeparationMode::reduced : SeparationMode::full_speed;
    c.reason = c.closest->distance < c.warning_distance_m ? "inside the warning distance" : "beyond the warning distance";
  }

  // Hysteresis: a stop ends only beyond S_p + resume_margin, and by itself only with auto_resume.
  const bool beyond_resume =
      c.observed && (!c.closest || c.closest->distance >= c.protective_distance_m + params_.resume_margin_m);
  clear_ok_ = beyond_resume && !stop;
  if (!stop && stopped_) {
    if (!beyond_resume) {
      stop = true;
      c.reason = "stopped: not yet beyond the resume distance";
    } else if (latched_) {
      stop = true;
      c.reason = "stopped: the person left; an operator must clear the stop (auto_resume false)";
    }
  }
  if (stop) {
    c.mode = SeparationMode::protective_stop;
    c.fraction = 0.0;
    if (!params_.auto_resume) latched_ = true;
  }
  stopped_ = stop;
  c.changed = c.mode != last_.mode || c.fraction != last_.fraction;
  last_ = c;
  return last_;
}

bool SeparationMonitor::clear() {
  if (!latched_) return true;
  if (!clear_ok_) return false;
  latched_ = false;
  stopped_ = false;
  return true;
}

}  // namespace aura::action
