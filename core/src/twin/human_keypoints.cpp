#include "human_keypoints.hpp"

#include <algorithm>
#include <cmath>

namespace aura::twin {

namespace {

using Vec3 = std::array<double, 3>;

Vec3 lerp3(const Vec3& a, const Vec3& b, double s) {
  return {a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])};
}

double smooth01(double x) {
  const double s = std::clamp(x, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace

KeypointsScript parse_keypoints_script(const nlohmann::json& j) {
  KeypointsScript k;
  k.shoulder_z_m = j["shoulder_z_m"].get<double>();
  k.hand_z_m = j["hand_z_m"].get<double>();
  for (const auto& r : j.value("reaches", nlohmann::json::array())) {
    ReachScript reach;
    reach.skill = r["skill"].get<std::string>();
    reach.after_s = r["after_s"].get<double>();
    reach.approach_s = r["approach_s"].get<double>();
    reach.hold_s = r["hold_s"].get<double>();
    reach.hand = r["hand"].get<std::size_t>();
    for (std::size_t i = 0; i < 3; ++i) reach.to_m[i] = r["to_m"][i].get<double>();
    k.reaches.push_back(std::move(reach));
  }
  return k;
}

HumanKeypoints::HumanKeypoints(KeypointsScript script, HumanLook look) : script_(std::move(script)), look_(look) {}

void HumanKeypoints::robot_started(const std::string& skill, double t) {
  for (std::size_t i = 0; i < script_.reaches.size(); ++i)
    if (script_.reaches[i].skill == skill) active_.push_back({i, t + script_.reaches[i].after_s, std::nullopt});
}

nlohmann::json HumanKeypoints::tick(double t, std::array<Vec2, 2>& hands) {
  std::array<Vec3, 2> hand3{};
  for (std::size_t h = 0; h < 2; ++h) hand3[h] = {hands[h][0], hands[h][1], script_.hand_z_m};
  for (auto& a : active_) {
    const ReachScript& r = script_.reaches[a.reach];
    if (t < a.start) continue;
    if (!a.from) a.from = hand3[r.hand];
    const double out = smooth01((t - a.start) / r.approach_s);
    const double back = smooth01((t - a.start - r.approach_s - r.hold_s) / r.approach_s);
    hand3[r.hand] = lerp3(*a.from, r.to_m, out * (1.0 - back));
    hands[r.hand] = {hand3[r.hand][0], hand3[r.hand][1]};
  }
  std::erase_if(active_, [&](const Active& a) {
    const ReachScript& r = script_.reaches[a.reach];
    return t > a.start + 2.0 * r.approach_s + r.hold_s;
  });
  nlohmann::json names = nlohmann::json::array(), points = nlohmann::json::array();
  const auto add = [&](const char* name, const Vec3& p) {
    names.push_back(name);
    points.push_back({p[0], p[1], p[2]});
  };
  // Index 0 is the operator's left arm (MediaPipe's names: the person's own left and right).
  const char* side[2] = {"left", "right"};
  for (std::size_t h = 0; h < 2; ++h) {
    const Vec3 shoulder{look_.shoulders[h][0], look_.shoulders[h][1], script_.shoulder_z_m};
    const std::string s = side[h];
    add((s + "_shoulder").c_str(), shoulder);
    add((s + "_elbow").c_str(), lerp3(shoulder, hand3[h], 0.5));
    add((s + "_wrist").c_str(), hand3[h]);
  }
  const Vec3 head{(look_.shoulders[0][0] + look_.shoulders[1][0]) / 2, (look_.shoulders[0][1] + look_.shoulders[1][1]) / 2,
                  script_.shoulder_z_m + 0.25};
  add("nose", head);
  return {{"t", t}, {"type", "human_keypoints"}, {"frame", "robot_base"}, {"names", names}, {"points", points}};
}

}  // namespace aura::twin
