// aura/action/separation.hpp -- speed and separation monitoring (SSM) in the form of
// ISO/TS 15066 clause 5.5.4: the protective separation distance, the closest approach of a
// person's keypoints to the arm's capsules (arm_model.hpp), and the command that follows.
//
// The protective separation distance at one instant (ISO/TS 15066 eq. 1, constant speeds):
//   S_p = v_h (T_r + T_s)      the person walking toward the robot while it reacts and stops
//       + v_r T_r              the robot moving toward the person while the system reacts
//       + S_s                  the robot's stopping distance
//       + C + Z_d + Z_r        intrusion distance, position uncertainty of person and robot
// v_h is the configured human speed (ISO 13855: 1.6 m/s walking); v_r the measured speed of
// the robot's closest point in the direction of the closest keypoint (>= 0: a robot moving
// away adds nothing), divided by the speed fraction in force: the speed at full speed, so
// that slowing down does not shrink S_p (conservative, and the fraction cannot oscillate
// through its own effect on v_r); while stopped, the largest such speed since the stop. The command, with d the closest distance keypoint -> capsule surface:
//   d <  S_p                          protective stop
//   S_p <= d < S_p + warning_margin   speed fraction min + (1 - min) (d - S_p) / margin,
//                                     rounded down to fraction_step (never below min);
//                                     a rise needs half a step more (hysteresis)
//   otherwise                         full speed (1)
// A stop holds until the person is back beyond S_p + resume_margin (hysteresis); then, with
// auto_resume, the monitor resumes by itself, without it clear() (an operator) must. When
// keypoints are missing or older than max_keypoint_age_s the monitor does what
// `when_unobserved` says (stop or full speed); nothing is assumed silently. A fresh message
// with no keypoints means that nobody is seen: full speed.
//
// This is an approximation for keeping distance from the arm's model; it is NOT a certified
// safety function (docs/robot.md). Pure computations; SeparationMonitor is a value type,
// not thread-safe. Allocation-free per update.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "aura/action/arm_model.hpp"

namespace aura::action {

inline constexpr std::size_t kMaxKeypoints = 33;  // the MediaPipe pose landmarks

enum class Unobserved { stop, full_speed };

struct SeparationParams {
  double human_speed_mps = 0.0;      // v_h
  double reaction_time_s = 0.0;      // T_r: sensing, this cycle, sending the command
  double stopping_time_s = 0.0;      // T_s
  double stopping_distance_m = 0.0;  // S_s
  double intrusion_m = 0.0;          // C
  double human_uncertainty_m = 0.0;  // Z_d
  double robot_uncertainty_m = 0.0;  // Z_r
  double warning_margin_m = 0.0;     // scaling band beyond S_p (> 0)
  double min_speed_fraction = 0.0;   // fraction at S_p, in (0, 1]
  double fraction_step = 0.0;        // quantization of the fraction, in (0, 1], dividing 1
  double resume_margin_m = 0.0;      // hysteresis beyond S_p before a stop ends (>= 0)
  bool auto_resume = false;
  double max_keypoint_age_s = 0.0;   // older keypoints count as unobserved (> 0)
  Unobserved when_unobserved = Unobserved::stop;
  ToolVolume tool;
};

// Problems with `p` as "field: found X, expected Y" (empty when it is usable).
std::vector<std::string> check(const SeparationParams& p);

// S_p for a robot speed toward the person of `robot_speed_mps`.
double protective_distance(const SeparationParams& p, double robot_speed_mps);

// The closest point of `capsule`'s axis to `point`, as the segment parameter in [0, 1].
double closest_parameter(const Eigen::Vector3d& point, const Capsule& capsule);

struct ClosestApproach {
  double distance = 0.0;          // keypoint to capsule surface, m (negative: inside it)
  std::size_t keypoint = 0;       // index into the keypoints
  ArmLink link = ArmLink::base;   // the capsule
  double along = 0.0;             // segment parameter of the closest point on the capsule's axis
};

// The closest keypoint/capsule pair; nullopt for no keypoints.
std::optional<ClosestApproach> closest_approach(std::span<const Eigen::Vector3d> keypoints, const ArmCapsules& arm);

// Speed (m/s) of the arm's point at `approach` toward its keypoint, at joints q moving with
// joint velocities qd (>= 0; 0 when moving away), by a central difference of the kinematics.
double speed_toward(const ClosestApproach& approach, const Eigen::Vector3d& keypoint, const Joints& q,
                    const Joints& qd, const ToolVolume& tool);

enum class SeparationMode { full_speed, reduced, protective_stop };
const char* to_string(SeparationMode mode);

struct SeparationInput {
  double t = 0.0;                                  // s, host time
  std::span<const Eigen::Vector3d> keypoints;      // base frame, m
  std::optional<double> keypoints_t;               // when they were seen; nullopt: never
  Joints q = Joints::Zero(), qd = Joints::Zero();  // the arm now
};

struct SeparationCommand {
  SeparationMode mode = SeparationMode::full_speed;
  double fraction = 1.0;      // speed fraction to apply (0 when stopped)
  bool observed = false;      // fresh keypoints were there
  std::optional<ClosestApproach> closest;
  double robot_speed_mps = 0.0;
  double protective_distance_m = 0.0;
  double warning_distance_m = 0.0;
  std::string_view reason;    // a static text: why this mode
  bool changed = false;       // mode or fraction differs from the previous update
};

class SeparationMonitor {
 public:
  // `params` must pass check() (throws std::invalid_argument listing the problems).
  explicit SeparationMonitor(SeparationParams params);

  const SeparationCommand& update(const SeparationInput& in);
  const SeparationCommand& last() const { return last_; }
  bool latched() const { return latched_; }
  // An operator clears a stop that does not resume by itself; false while the person is
  // still within S_p + resume_margin (the stop stays).
  bool clear();
  const SeparationParams& params() const { return params_; }

 private:
  SeparationParams params_;
  SeparationCommand last_;
  bool stopped_ = false;
  bool latched_ = false;   // stopped, waiting for clear() (auto_resume false)
  bool clear_ok_ = false;  // the last update found the person beyond the resume distance
  double held_speed_ = 0.0;  // the robot's full speed toward the person used for S_p (held while stopped)
};

}  // namespace aura::action
