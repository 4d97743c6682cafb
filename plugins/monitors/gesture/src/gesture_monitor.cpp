#include "auraplug/gesture/gesture_monitor.hpp"

#include <stdexcept>

namespace aura::gesture {


Config parse_config(const nlohmann::json& j, const nlohmann::json& task) {
  if (!j.is_object()) throw std::invalid_argument("gesture: config: expected an object");
  Config c;
  c.input = pose::parse_pose_input(j, c.input, "gesture");
  c.enter_frames = j.value("enter_frames", c.enter_frames);
  c.exit_frames = j.value("exit_frames", c.exit_frames);
  c.min_hand_score = j.value("min_hand_score", c.min_hand_score);
  c.stop_variable = j.value("stop_variable", std::string());
  if (j.contains("classifier")) {
    const auto& k = j["classifier"];
    c.classifier.extended_max_bend_deg = k.value("extended_max_bend_deg", c.classifier.extended_max_bend_deg);
    c.classifier.folded_min_bend_deg = k.value("folded_min_bend_deg", c.classifier.folded_min_bend_deg);
    c.classifier.thumb_out_ratio = k.value("thumb_out_ratio", c.classifier.thumb_out_ratio);
    c.classifier.up_max_angle_deg = k.value("up_max_angle_deg", c.classifier.up_max_angle_deg);
  }
  if (c.classifier.folded_min_bend_deg < c.classifier.extended_max_bend_deg)
    throw std::invalid_argument("gesture: config /classifier/folded_min_bend_deg: found less than extended_max_bend_deg, expected at least it");
  if (!c.stop_variable.empty()) {
    const nlohmann::json* variables = nullptr;
    if (task.contains("state_schema") && task["state_schema"].is_object() && task["state_schema"].contains("variables"))
      variables = &task["state_schema"]["variables"];
    if (!variables || !variables->is_object() || !variables->contains(c.stop_variable))
      throw std::invalid_argument("gesture: config /stop_variable: found \"" + c.stop_variable +
                                  "\", expected a boolean variable of the task's state_schema.json");
    const auto& v = (*variables)[c.stop_variable];
    if (!v.is_object() || v.value("type", std::string()) != "boolean")
      throw std::invalid_argument("gesture: config /stop_variable: \"" + c.stop_variable + "\" has type " +
                                  (v.is_object() ? v.value("type", std::string("?")) : std::string("?")) +
                                  ", expected boolean");
  }
  return c;
}

GestureMonitor::GestureMonitor(Config config)
    : config_(std::move(config)), hysteresis_(config_.enter_frames, config_.exit_frames) {}

nlohmann::json GestureMonitor::extension() const {
  return {{"gesture",
           {{"class", to_string(hysteresis_.stable())},
            {"stopped", stopped_},
            {"since", since_},
            {"source", config_.input.source},
            {"available", !outage_reported_},
            {"reason", nullptr}}}};
}

std::optional<nlohmann::json> GestureMonitor::observe(const pose::PoseMessage& message, double t) {
  if (!message.hands) return std::nullopt;
  Gesture frame = Gesture::none;
  const pose::Hand* by = nullptr;
  for (const auto& hand : *message.hands) {
    if (hand.score < config_.min_hand_score) continue;
    const Gesture g = classify(hand, config_.classifier);
    if (!by || rank(g) > rank(frame)) {
      frame = g;
      by = &hand;
    }
  }
  const bool was_out = outage_reported_;
  outage_reported_ = false;
  const auto changed = hysteresis_.observe(frame);
  if (!changed && !was_out) return std::nullopt;
  nlohmann::json patch = nlohmann::json::object();
  if (changed) {
    since_ = t;
    const Gesture g = *changed;
    nlohmann::json events = nlohmann::json::array();
    if (g != Gesture::none) {
      nlohmann::json e = {{"type", "gesture"}, {"gesture", to_string(g)}};
      if (by && g == frame) {
        if (!by->handedness.empty()) e["hand"] = by->handedness;
        e["score"] = by->score;
      }
      events.push_back(std::move(e));
    }
    const bool stop = rank(g) == 2, resume = rank(g) == 1;
    if ((stop && !stopped_) || (resume && stopped_)) {
      stopped_ = stop;
      events.push_back({{"type", stop ? "safety_stop" : "safety_resume"}, {"gesture", to_string(g)}});
      if (!config_.stop_variable.empty()) patch["state"] = {{config_.stop_variable, stopped_}};
    }
    if (!events.empty()) patch["events"] = std::move(events);
  }
  patch["extensions"] = extension();
  return patch;
}

std::optional<nlohmann::json> GestureMonitor::unavailable(const std::string& reason) {
  if (outage_reported_) return std::nullopt;
  outage_reported_ = true;
  nlohmann::json patch = {{"extensions", extension()}};
  patch["extensions"]["gesture"]["reason"] = reason;
  return patch;
}

}  // namespace aura::gesture
