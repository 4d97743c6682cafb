// auraplug/gesture/classifier.hpp -- a geometric hand-gesture classifier over the 21 MediaPipe
// hand landmarks, and the hysteresis that turns per-frame classes into stable ones.
//
// A finger (index..pinky) is *extended* when the bends at its PIP and DIP joints add up to
// less than `extended_max_bend_deg` and its tip is farther from the wrist than its PIP;
// *folded* when they add up to more than `folded_min_bend_deg` or the tip is nearer the
// wrist than the PIP. The thumb is extended when its MCP + IP bend is below
// `extended_max_bend_deg` and its tip is at least `thumb_out_ratio` palm lengths (wrist to
// middle MCP) from the index MCP. Then:
//   Open_Palm    four fingers and the thumb extended
//   Pointing_Up  index extended, middle/ring/pinky folded, index (MCP->tip) pointing up
//   Victory      index and middle extended, ring and pinky folded
//   Thumb_Up     four fingers folded, thumb extended, thumb (MCP->tip) pointing up
//   none         anything else
// "Up" is image up (y decreasing) within `up_max_angle_deg`. Scale- and position-invariant.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "auraplug/pose/pose_message.hpp"

namespace aura::gesture {

enum class Gesture { none, open_palm, pointing_up, thumb_up, victory };

// "none", "Open_Palm", "Pointing_Up", "Thumb_Up", "Victory" (the engine's rule names).
const char* to_string(Gesture g);
std::optional<Gesture> gesture_from_string(std::string_view name);

struct ClassifierConfig {
  double extended_max_bend_deg = 45.0;
  double folded_min_bend_deg = 80.0;
  double thumb_out_ratio = 0.5;
  double up_max_angle_deg = 45.0;
};

enum class FingerState { extended, folded, unclear };

struct HandReading {
  std::array<FingerState, 5> fingers{};  // thumb, index, middle, ring, pinky
  Gesture gesture = Gesture::none;
};

HandReading read_hand(const pose::Hand& hand, const ClassifierConfig& config);
inline Gesture classify(const pose::Hand& hand, const ClassifierConfig& config) {
  return read_hand(hand, config).gesture;
}

// Stop gestures outrank resume gestures, which outrank none: with two hands in view, the
// frame's class is the highest-ranked one.
int rank(Gesture g);

// Per-frame classes in, stable class out. A class becomes stable after `enter_frames`
// consecutive frames of it; a stable class is left (to none) after `exit_frames`
// consecutive frames of anything else, or at once for another class that has itself
// reached `enter_frames`.
class Hysteresis {
 public:
  Hysteresis(int enter_frames, int exit_frames) : enter_(enter_frames), exit_(exit_frames) {}
  // Returns the new stable class when this frame changed it.
  std::optional<Gesture> observe(Gesture frame_class);
  Gesture stable() const { return stable_; }

 private:
  int enter_, exit_;
  Gesture stable_ = Gesture::none;
  Gesture candidate_ = Gesture::none;
  int run_ = 0, misses_ = 0;
};

}  // namespace aura::gesture
