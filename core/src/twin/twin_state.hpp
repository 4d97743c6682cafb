// twin_state.hpp -- the records the twin keeps of its person and its expert robot between
// ticks, and the small geometry it animates them with (private to twin.cpp and
// hand_animation.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/task/task.hpp"
#include "aura/twin/script.hpp"
#include "aura/twin/twin.hpp"

namespace aura::twin::detail {

inline constexpr double kPickRadiusM = 0.08;
inline constexpr double kEps = 1e-9;

inline Vec2 lerp(const Vec2& a, const Vec2& b, double s) { return {a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s}; }
inline double smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}
inline double dist(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

// Skill -> objects its effects put at `region` ("resin_bottle.location": "workplace").
inline std::vector<std::string> objects_brought(const task::Skill& skill, const std::string& region) {
  std::vector<std::string> out;
  for (const auto& e : skill.effects) {
    const auto dot = e.field.find(".location");
    if (dot == std::string::npos || dot + 9 != e.field.size()) continue;
    if (const auto* v = std::get_if<std::string>(&e.value); v && *v == region) out.push_back(e.field.substr(0, dot));
  }
  return out;
}

// The script's render settings with the run's --width/--height/--fps overrides; a width
// alone keeps the aspect ratio, and the pixel scale follows the width.
inline RenderConfig scaled_render(const RenderConfig& scripted, const TwinOptions& options) {
  RenderConfig render = scripted;
  if (options.width) render.width = *options.width;
  if (options.height) render.height = *options.height;
  if (options.fps) render.fps = *options.fps;
  if (options.width && !options.height) render.height = render.width * scripted.height / scripted.width;
  const double scale = static_cast<double>(render.width) / scripted.width;
  render.px_per_m *= scale;
  render.base_px = {render.base_px[0] * scale, render.base_px[1] * scale};
  return render;
}

// What the person is doing: a step's own activity, or fetching an object a step waits for.
enum class PersonActivity { step, fetch };

struct CurrentActivity {
  PersonActivity kind = PersonActivity::step;
  std::string step;  // the step (kind step) or the step waiting for the object (fetch)
  double start = 0.0, end = 0.0;
  std::vector<Vec2> touch;                                 // touch targets
  std::vector<std::pair<std::string, std::string>> carry;  // object -> region
  int hand = 1;
};

// A step waiting for an object that is not where it needs it.
struct WaitingFetch {
  std::string step, object;
  double since = 0.0;
  bool asked = false;
};

// A done_when step whose own activity ended.
struct AwaitingArrivals {
  std::string step;
  std::size_t arrived = 0;  // done_when objects at their region
  double since = 0.0;       // last arrival (or the activity's end)
  bool gave_up = false;     // fallback_after_s passed: the person sorts the rest now
};

// Expert mode: an intervention due.
struct DueIntervention {
  std::string skill;
  nlohmann::json parameters;
  double due = 0.0;
};

// Expert mode: the skill the robot runs now.
struct ExpertSkillRun {
  std::string skill;
  nlohmann::json parameters;
  double start = 0.0;
};

// An annotations.json intervention; a template skill's arguments go with it, since the
// evaluation tells moves of different objects apart by them (docs/evaluation.md).
inline nlohmann::json intervention(const std::string& skill, const nlohmann::json& parameters, double start, double end) {
  nlohmann::json out = {{"skill", skill}, {"start", start}, {"end", end}};
  if (parameters.is_object() && !parameters.empty()) out["parameters"] = parameters;
  return out;
}

// The person's hands at `now` (hand_animation.cpp): at rest (one wiggling) with nothing under
// way; otherwise the activity's hand reaches, dwells and returns, and a carried object follows
// it from where it was picked up (`carry_origin`, per object) and lands on its slot, its
// location "human" while in the hand.
void animate_hands(SceneState& scene, const Script& script, const CurrentActivity* current, double now,
                   std::map<std::string, Vec2>& carry_origin);

}  // namespace aura::twin::detail
