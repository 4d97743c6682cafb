// A synthetic hand for tests: 21 MediaPipe-order landmarks of an upright right hand (palm
// facing the camera, fingers up, image y down), each finger straight or curled, then
// rotated, scaled and moved in the image. Curls bend toward the camera (depth, z) by
// default, or in the image plane (so a 2D-only reading still sees them).
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

#include "auraplug/pose/pose_message.hpp"

namespace aura::test {

struct HandSpec {
  bool thumb = true, index = true, middle = true, ring = true, pinky = true;  // extended?
  double rotation_deg = 0.0;  // clockwise in the image
  double scale = 100.0;       // px per palm length (wrist to middle MCP)
  double x = 320.0, y = 400.0;
  bool curl_in_plane = false;
  double jitter = 0.0;  // +- px added to every coordinate, deterministic pattern
};

inline pose::Hand make_hand(const HandSpec& s) {
  struct V {
    double x, y, z;
  };
  const auto add = [](V a, V b, double k) { return V{a.x + b.x * k, a.y + b.y * k, a.z + b.z * k}; };
  std::array<V, 21> p{};
  p[0] = {0, 0, 0};
  const double deg = 3.14159265358979323846 / 180.0;
  // One chain of 4 points from `base` along `dir`, cumulative bends `b` (degrees).
  const auto chain = [&](int first, V base, V dir, std::array<double, 3> lengths, std::array<double, 3> bends,
                         V curl_dir) {
    p[static_cast<std::size_t>(first)] = base;
    double angle = 0.0;
    V at = base;
    for (int k = 0; k < 3; ++k) {
      angle += bends[static_cast<std::size_t>(k)] * deg;
      const V d{dir.x * std::cos(angle) + curl_dir.x * std::sin(angle), dir.y * std::cos(angle) + curl_dir.y * std::sin(angle),
                dir.z * std::cos(angle) + curl_dir.z * std::sin(angle)};
      at = add(at, d, lengths[static_cast<std::size_t>(k)]);
      p[static_cast<std::size_t>(first + k + 1)] = at;
    }
  };
  const V up{0, -1, 0};
  const V toward_camera{0, 0, -1};
  const V down{0, 1, 0};
  const V curl = s.curl_in_plane ? down : toward_camera;
  const std::array<double, 3> fold{70, 100, 60}, straight{0, 3, 3};
  struct F {
    V mcp;
    bool extended;
    std::array<double, 3> lengths;
  };
  const F fingers[4] = {{{-0.30, -0.95, 0}, s.index, {0.40, 0.24, 0.20}},
                        {{0.00, -1.00, 0}, s.middle, {0.44, 0.27, 0.22}},
                        {{0.27, -0.95, 0}, s.ring, {0.40, 0.25, 0.21}},
                        {{0.50, -0.85, 0}, s.pinky, {0.32, 0.19, 0.18}}};
  for (int i = 0; i < 4; ++i) {
    const F& f = fingers[i];
    // A finger's chain starts at its MCP: chain() fills mcp, pip, dip, tip.
    chain(5 + 4 * i, f.mcp, up, f.lengths, f.extended ? straight : fold, curl);
  }
  const double r = std::sqrt(0.5);
  if (s.thumb) {
    chain(1, {-0.35, -0.30, 0}, {-r, -r, 0}, {0.30, 0.30, 0.25}, {0, 3, 3}, {0, 0, -1});
  } else {
    chain(1, {-0.35, -0.30, 0}, {-r * 0.3, -1.0, 0}, {0.30, 0.25, 0.22}, {30, 50, 40}, {1, 0, 0});
  }
  pose::Hand hand;
  hand.handedness = "Right";
  const double c = std::cos(s.rotation_deg * deg), sn = std::sin(s.rotation_deg * deg);
  for (std::size_t i = 0; i < 21; ++i) {
    const double j = s.jitter * (((i * 7919) % 11) / 5.0 - 1.0);
    hand.landmarks[i] = {s.x + s.scale * (p[i].x * c - p[i].y * sn) + j, s.y + s.scale * (p[i].x * sn + p[i].y * c) - j,
                         s.scale * p[i].z};
  }
  return hand;
}

inline nlohmann::json hand_json(const pose::Hand& hand) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& q : hand.landmarks) points.push_back({q.x, q.y, q.z});
  return {{"landmarks", points}, {"handedness", hand.handedness}, {"score", hand.score}};
}

// A "hand_landmarks" event with the given hands (none = an empty list: nothing in view).
inline nlohmann::json hands_event(double t, const std::vector<pose::Hand>& hands) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& h : hands) list.push_back(hand_json(h));
  return {{"t", t}, {"type", "hand_landmarks"}, {"hands", list}};
}

inline HandSpec open_palm() { return {}; }
inline HandSpec pointing_up() { return {false, true, false, false, false}; }
inline HandSpec victory() { return {false, true, true, false, false}; }
inline HandSpec thumb_up() {
  HandSpec s{true, false, false, false, false};
  s.rotation_deg = 45.0;  // turns the extended thumb (up-left in the hand's frame) straight up
  return s;
}
inline HandSpec fist() { return {false, false, false, false, false}; }

}  // namespace aura::test
