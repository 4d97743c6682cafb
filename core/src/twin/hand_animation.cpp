#include <algorithm>
#include <cmath>

#include "twin_state.hpp"

namespace aura::twin::detail {

namespace {

ObjectState& object_in(SceneState& scene, const std::string& id) {
  return *std::find_if(scene.objects.begin(), scene.objects.end(), [&](const ObjectState& o) { return o.id == id; });
}

}  // namespace

void animate_hands(SceneState& scene, const Script& script, const CurrentActivity* current, double now,
                   std::map<std::string, Vec2>& carry_origin) {
  scene.hands = script.human.rest;
  const double wiggle = 0.01 * std::sin(now * 2.1);
  scene.hands[0][1] += wiggle;
  if (!current) return;
  const double span = std::max(current->end - current->start, kEps);
  const double s = std::clamp((now - current->start) / span, 0.0, 1.0);
  Vec2& hand = scene.hands[static_cast<std::size_t>(current->hand)];
  const Vec2 rest = script.human.rest[static_cast<std::size_t>(current->hand)];
  if (!current->carry.empty()) {
    const auto& [o, region] = current->carry.front();
    ObjectState& obj = object_in(scene, o);
    const Vec2 from = obj.position;
    const Vec2 to = script.objects.at(o).slots.at(region);
    if (s < 0.35) {
      hand = lerp(rest, from, smooth(s / 0.35));
    } else if (s < 0.75) {
      if (obj.location != "human") carry_origin[o] = obj.position;
      obj.location = "human";
      hand = lerp(carry_origin[o], to, smooth((s - 0.35) / 0.4));
      obj.position = hand;
    } else {
      obj.position = to;
      obj.location = region;
      hand = lerp(to, rest, smooth((s - 0.75) / 0.25));
    }
    return;
  }
  if (current->touch.empty()) return;
  const double n = static_cast<double>(current->touch.size());
  const std::size_t i = std::min(current->touch.size() - 1, static_cast<std::size_t>(s * n));
  const double local = s * n - static_cast<double>(i);
  const Vec2 prev = i == 0 ? rest : current->touch[i - 1];
  hand = lerp(prev, current->touch[i], smooth(local / 0.35));
  if (local > 0.35) {
    hand[0] += 0.015 * std::sin(now * 5.0);
    hand[1] += 0.015 * std::cos(now * 4.0);
  }
}

}  // namespace aura::twin::detail
