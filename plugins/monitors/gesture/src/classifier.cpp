#include "auraplug/gesture/classifier.hpp"

#include <algorithm>
#include <cmath>

namespace aura::gesture {
namespace {

using pose::Point;
constexpr double kPi = 3.14159265358979323846;

Point sub(const Point& a, const Point& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double norm(const Point& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
double dist(const Point& a, const Point& b) { return norm(sub(a, b)); }

// Bend at joint b of the chain a-b-c: 0 when straight, 180 when folded back.
double bend_deg(const Point& a, const Point& b, const Point& c) {
  const Point u = sub(b, a), v = sub(c, b);
  const double nu = norm(u), nv = norm(v);
  if (nu <= 0.0 || nv <= 0.0) return 0.0;
  const double cosine = std::clamp((u.x * v.x + u.y * v.y + u.z * v.z) / (nu * nv), -1.0, 1.0);
  return std::acos(cosine) * 180.0 / kPi;
}

// Angle between the image-plane direction from->to and image up (0, -1).
double from_up_deg(const Point& from, const Point& to) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  const double n = std::hypot(dx, dy);
  if (n <= 0.0) return 180.0;
  return std::acos(std::clamp(-dy / n, -1.0, 1.0)) * 180.0 / kPi;
}

FingerState finger(const pose::Hand& h, int mcp, const ClassifierConfig& c) {
  const auto& p = h.landmarks;
  const double bend = bend_deg(p[mcp], p[mcp + 1], p[mcp + 2]) + bend_deg(p[mcp + 1], p[mcp + 2], p[mcp + 3]);
  const bool tip_out = dist(p[0], p[mcp + 3]) > dist(p[0], p[mcp + 1]);
  if (bend < c.extended_max_bend_deg && tip_out) return FingerState::extended;
  if (bend > c.folded_min_bend_deg || !tip_out) return FingerState::folded;
  return FingerState::unclear;
}

FingerState thumb(const pose::Hand& h, const ClassifierConfig& c) {
  using namespace pose::landmark;
  const auto& p = h.landmarks;
  const double bend = bend_deg(p[thumb_cmc], p[thumb_mcp], p[thumb_ip]) + bend_deg(p[thumb_mcp], p[thumb_ip], p[thumb_tip]);
  const double palm = dist(p[wrist], p[middle_mcp]);
  const bool out = palm > 0.0 && dist(p[thumb_tip], p[index_mcp]) >= c.thumb_out_ratio * palm;
  if (bend < c.extended_max_bend_deg && out) return FingerState::extended;
  return FingerState::folded;
}

}  // namespace

const char* to_string(Gesture g) {
  switch (g) {
    case Gesture::open_palm: return "Open_Palm";
    case Gesture::pointing_up: return "Pointing_Up";
    case Gesture::thumb_up: return "Thumb_Up";
    case Gesture::victory: return "Victory";
    case Gesture::none: break;
  }
  return "none";
}

std::optional<Gesture> gesture_from_string(std::string_view name) {
  for (Gesture g : {Gesture::none, Gesture::open_palm, Gesture::pointing_up, Gesture::thumb_up, Gesture::victory})
    if (name == to_string(g)) return g;
  return std::nullopt;
}

int rank(Gesture g) {
  switch (g) {
    case Gesture::open_palm:
    case Gesture::pointing_up: return 2;
    case Gesture::thumb_up:
    case Gesture::victory: return 1;
    case Gesture::none: break;
  }
  return 0;
}

HandReading read_hand(const pose::Hand& hand, const ClassifierConfig& c) {
  using namespace pose::landmark;
  HandReading r;
  r.fingers[0] = thumb(hand, c);
  const int mcps[4] = {index_mcp, middle_mcp, ring_mcp, pinky_mcp};
  for (int i = 0; i < 4; ++i) r.fingers[static_cast<std::size_t>(i) + 1] = finger(hand, mcps[i], c);
  const auto is = [&](std::size_t i, FingerState s) { return r.fingers[i] == s; };
  const auto E = FingerState::extended, F = FingerState::folded;
  const auto& p = hand.landmarks;
  if (is(0, E) && is(1, E) && is(2, E) && is(3, E) && is(4, E)) {
    r.gesture = Gesture::open_palm;
  } else if (is(1, E) && is(2, F) && is(3, F) && is(4, F) && from_up_deg(p[index_mcp], p[index_mcp + 3]) <= c.up_max_angle_deg) {
    r.gesture = Gesture::pointing_up;
  } else if (is(1, E) && is(2, E) && is(3, F) && is(4, F)) {
    r.gesture = Gesture::victory;
  } else if (is(0, E) && is(1, F) && is(2, F) && is(3, F) && is(4, F) &&
             from_up_deg(p[thumb_mcp], p[thumb_tip]) <= c.up_max_angle_deg) {
    r.gesture = Gesture::thumb_up;
  }
  return r;
}

std::optional<Gesture> Hysteresis::observe(Gesture g) {
  if (g == stable_) {
    candidate_ = g;
    run_ = 0;
    misses_ = 0;
    return std::nullopt;
  }
  ++misses_;
  if (g == candidate_) {
    ++run_;
  } else {
    candidate_ = g;
    run_ = 1;
  }
  if (g != Gesture::none && run_ >= enter_) {
    stable_ = g;
    run_ = 0;
    misses_ = 0;
    return stable_;
  }
  if (stable_ != Gesture::none && misses_ >= exit_) {
    stable_ = Gesture::none;
    misses_ = 0;
    return stable_;
  }
  return std::nullopt;
}

}  // namespace aura::gesture
