#include "aura/action/urscript.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace aura::action::urscript {

Eigen::Vector3d to_rotation_vector(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // the same rotation, angle in [0, pi]
  const double s = q.vec().norm();
  if (s < 1e-12) return Eigen::Vector3d::Zero();
  const double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() / s * angle;
}

Eigen::Quaterniond from_rotation_vector(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
}

std::array<double, 6> to_ur_pose(const Pose& pose) {
  const Eigen::Vector3d r = to_rotation_vector(pose.orientation);
  return {pose.position.x(), pose.position.y(), pose.position.z(), r.x(), r.y(), r.z()};
}

Pose from_ur_pose(const std::array<double, 6>& p) {
  Pose pose;
  pose.position = {p[0], p[1], p[2]};
  pose.orientation = from_rotation_vector({p[3], p[4], p[5]});
  return pose;
}

std::string number(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("urscript: a non-finite number cannot be written");
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string s(buffer, r.ptr);
  // URScript reads "1e-05" fine, but an integer literal would be an int: keep it a float.
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

namespace {

template <class Vector>
std::string list(const Vector& v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + number(v[i]);
  return s + "]";
}

std::string program(const std::string& name, const std::string& body) {
  return "def " + name + "():\n" + body + "end\n";
}

// The watch loop: runs one control cycle at a time while `condition` holds; when the
// heartbeat register has not changed for the timeout, `on_timeout` stops the arm, then halt.
std::string watch(const std::string& condition, const Watchdog& w, const std::string& on_timeout) {
  const std::string reg = "read_input_integer_register(" + std::to_string(w.register_index) + ")";
  const std::string timeout = number(w.timeout_s);
  return "  aura_beat = " + reg + "\n"
         "  aura_quiet = 0.0\n"
         "  while " + condition + ":\n"
         "    sync()\n"
         "    aura_now = " + reg + "\n"
         "    if aura_now != aura_beat:\n"
         "      aura_beat = aura_now\n"
         "      aura_quiet = 0.0\n"
         "    else:\n"
         "      aura_quiet = aura_quiet + get_steptime()\n"
         "      if aura_quiet > " + timeout + ":\n"
         "        textmsg(\"aura: no heartbeat from the host for " + timeout + " s, stopping the arm\")\n" +
         on_timeout +
         "        stopj(" + number(w.deceleration) + ")\n"
         "        halt\n"
         "      end\n"
         "    end\n"
         "  end\n";
}

// `motion` (statements, one per line at the thread's indentation) in the thread aura_motion,
// watched by the main loop until it ends.
std::string watched_motion(const std::string& name, const std::string& motion, const Watchdog& w) {
  return program(name, "  global aura_done = False\n"
                       "  thread aura_motion():\n"
                       "    " + motion + "\n"
                       "    global aura_done = True\n"
                       "  end\n"
                       "  aura_motion_thread = run aura_motion()\n" +
                           watch("not aura_done", w, "        kill aura_motion_thread\n"));
}

}  // namespace

std::string movej(const std::string& name, const Joints& target, double speed, const MotionLimits& limits,
                  const Watchdog& watchdog) {
  return watched_motion(name, "movej(" + list(target, 6) + ", a=" + number(speed * limits.joint_acceleration) +
                                  ", v=" + number(speed * limits.joint_velocity) + ")",
                        watchdog);
}

std::string movel(const std::string& name, const Pose& target, double speed, const MotionLimits& limits,
                  const Watchdog& watchdog) {
  return watched_motion(name, "movel(p" + list(to_ur_pose(target), 6) + ", a=" + number(speed * limits.linear_acceleration) +
                                  ", v=" + number(speed * limits.linear_velocity) + ")",
                        watchdog);
}

std::string speedj(const std::string& name, const Joints& velocity, double acceleration, double hold_s,
                   const Watchdog& watchdog) {
  const std::string a = number(acceleration);
  return watched_motion(name, "speedj(" + list(velocity, 6) + ", a=" + a + ", t=" + number(hold_s) + ")\n    stopj(" + a + ")",
                        watchdog);
}

std::string force_mode(const std::string& name, const ForceMode& f, const Watchdog& watchdog) {
  std::string selection = "[";
  for (int i = 0; i < 6; ++i) selection += std::string(i ? ", " : "") + (f.selection[static_cast<std::size_t>(i)] ? "1" : "0");
  selection += "]";
  return program(name, "  force_mode(p" + list(f.task_frame, 6) + ", " + selection + ", " + list(f.wrench, 6) + ", " +
                           std::to_string(f.type) + ", " + list(f.limits, 6) + ")\n" +
                           watch("True", watchdog, "        end_force_mode()\n"));
}

std::string end_force_mode(const std::string& name) { return program(name, "  end_force_mode()\n"); }

std::string stopj(const std::string& name, double deceleration) {
  return program(name, "  stopj(" + number(deceleration) + ")\n");
}

}  // namespace aura::action::urscript
