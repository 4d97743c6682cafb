#include "auraplug/activity/activity_gate.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace aura::activity {

Config parse_config(const nlohmann::json& j, const nlohmann::json& task) {
  if (!j.is_object()) throw std::invalid_argument("activity: config: expected an object");
  Config c;
  c.input = pose::parse_pose_input(j, c.input, "activity");
  c.threshold_px = j.value("threshold_px", c.threshold_px);
  c.min_keypoint_score = j.value("min_keypoint_score", c.min_keypoint_score);
  c.hold_s = j.value("hold_s", c.hold_s);
  c.stale_after_s = j.value("stale_after_s", c.stale_after_s);
  c.state_variable = j.value("state_variable", std::string());
  if (!c.state_variable.empty()) {
    const nlohmann::json* variables = nullptr;
    if (task.contains("state_schema") && task["state_schema"].is_object() && task["state_schema"].contains("variables"))
      variables = &task["state_schema"]["variables"];
    const bool boolean = variables && variables->is_object() && variables->contains(c.state_variable) &&
                         (*variables)[c.state_variable].is_object() &&
                         (*variables)[c.state_variable].value("type", std::string()) == "boolean";
    if (!boolean)
      throw std::invalid_argument("activity: config /state_variable: found \"" + c.state_variable +
                                  "\", expected a boolean variable of the task's state_schema.json");
  }
  return c;
}

std::optional<double> mean_displacement(const pose::Body& a, const pose::Body& b, double min_score) {
  const std::size_t n = std::min(a.keypoints.size(), b.keypoints.size());
  double sum = 0.0;
  int seen = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto &p = a.keypoints[i], &q = b.keypoints[i];
    if (p.score < min_score || q.score < min_score) continue;
    sum += std::hypot(q.x - p.x, q.y - p.y);
    ++seen;
  }
  if (seen == 0) return std::nullopt;
  return sum / seen;
}

ActivityGate::ActivityGate(Config config) : config_(std::move(config)) {}

std::optional<nlohmann::json> ActivityGate::set(bool active, bool fallback, std::optional<double> displacement,
                                                const std::string& reason) {
  if (reported_ && active == active_ && fallback == fallback_) return std::nullopt;
  reported_ = true;
  active_ = active;
  fallback_ = fallback;
  nlohmann::json ext = {{"active", active},
                        {"displacement_px", displacement ? nlohmann::json(*displacement) : nlohmann::json()},
                        {"fallback", fallback},
                        {"reason", reason.empty() ? nlohmann::json() : nlohmann::json(reason)},
                        {"source", config_.input.source}};
  nlohmann::json patch = {{"extensions", {{"activity", ext}}}};
  if (!config_.state_variable.empty()) patch["state"] = {{config_.state_variable, active}};
  return patch;
}

std::optional<nlohmann::json> ActivityGate::observe(const pose::PoseMessage& message, double t) {
  if (!message.bodies) return std::nullopt;
  last_seen_t_ = t;
  std::optional<double> displacement;
  if (message.bodies->empty()) {
    previous_.reset();
  } else {
    const pose::Body* best = &message.bodies->front();
    for (const auto& b : *message.bodies)
      if (b.score > best->score) best = &b;
    if (previous_) displacement = mean_displacement(*previous_, *best, config_.min_keypoint_score);
    previous_ = *best;
  }
  if (displacement && *displacement > config_.threshold_px) last_motion_t_ = t;
  const bool active = last_motion_t_ && t - *last_motion_t_ <= config_.hold_s + 1e-9;
  return set(active, false, displacement, "");
}

std::optional<nlohmann::json> ActivityGate::tick(double t) {
  if (!last_seen_t_)
    return set(true, true, std::nullopt, "no " + config_.input.event_type + " received yet: gate always on");
  if (t - *last_seen_t_ > config_.stale_after_s + 1e-9) {
    previous_.reset();
    char age[32];
    std::snprintf(age, sizeof age, "%.1f", t - *last_seen_t_);
    return set(true, true, std::nullopt, std::string("no keypoints for ") + age + " s: gate always on");
  }
  if (active_ && !fallback_ && last_motion_t_ && t - *last_motion_t_ > config_.hold_s + 1e-9)
    return set(false, false, std::nullopt, "");
  return std::nullopt;
}

std::optional<nlohmann::json> ActivityGate::unavailable(const std::string& reason, double) {
  previous_.reset();
  last_seen_t_.reset();
  return set(true, true, std::nullopt, "pose source unavailable (" + reason + "): gate always on");
}

}  // namespace aura::activity
