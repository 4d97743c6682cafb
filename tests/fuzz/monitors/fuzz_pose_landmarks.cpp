// Fuzzes the pose message parser (hand landmarks, body keypoints) and what reads its
// result: any bytes either parse into finite points that the gesture monitor and the
// activity gate accept, or are refused with PoseMessageError. Nothing else may escape.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "auraplug/activity/activity_gate.hpp"
#include "auraplug/gesture/gesture_monitor.hpp"
#include "auraplug/pose/pose_message.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static aura::gesture::GestureMonitor gesture(aura::gesture::parse_config({{"enter_frames", 1}}, nlohmann::json::object()));
  static aura::activity::ActivityGate activity(aura::activity::parse_config(nlohmann::json::object(), nlohmann::json::object()));
  static double t = 0.0;
  aura::pose::PoseMessage message;
  try {
    message = aura::pose::parse_pose_text(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const aura::pose::PoseMessageError&) {
    return 0;
  }
  if (message.hands)
    for (const auto& h : *message.hands)
      for (const auto& p : h.landmarks)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
  if (message.bodies)
    for (const auto& b : *message.bodies)
      for (const auto& k : b.keypoints)
        if (!(k.score >= 0.0 && k.score <= 1.0)) __builtin_trap();
  t += 0.1;
  if (auto patch = gesture.observe(message, t)) (void)patch->dump();
  if (auto patch = activity.observe(message, t)) (void)patch->dump();
  return 0;
}
