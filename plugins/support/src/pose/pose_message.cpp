#include "auraplug/pose/pose_message.hpp"

#include <cmath>

#include "aura/json/diagnostic.hpp"
#include "aura/json/parse.hpp"

namespace aura::pose {
namespace {

[[noreturn]] void fail(std::string_view what, const std::string& pointer, const std::string& found,
                       const std::string& expected) {
  throw PoseMessageError(std::string(what) + ": " + (pointer.empty() ? "/" : pointer) + ": found " + found +
                         ", expected " + expected);
}

std::string describe(const nlohmann::json& j) {
  if (j.is_null()) return "null";
  if (j.is_string()) return "a string";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "the number " + j.dump();
  if (j.is_array()) return "an array of " + std::to_string(j.size());
  return "an object";
}

double number(const nlohmann::json& j, std::string_view what, const std::string& pointer) {
  if (!j.is_number()) fail(what, pointer, describe(j), "a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(what, pointer, "a non-finite number", "a finite number");
  return v;
}

double score(const nlohmann::json& parent, std::string_view what, const std::string& pointer) {
  if (!parent.contains("score")) return 1.0;
  const double s = number(parent["score"], what, pointer + "/score");
  if (s < 0.0 || s > 1.0) fail(what, pointer + "/score", "the number " + parent["score"].dump(), "a score in 0..1");
  return s;
}

// [x, y], [x, y, third] or {"x", "y", third_key}; returns x, y, third (or `third_default`).
std::array<double, 3> point(const nlohmann::json& j, const char* third_key, double third_default,
                            std::string_view what, const std::string& pointer) {
  std::array<double, 3> out{0.0, 0.0, third_default};
  if (j.is_array()) {
    if (j.size() < 2 || j.size() > 3) fail(what, pointer, describe(j), "[x, y] or [x, y, " + std::string(third_key) + "]");
    for (std::size_t i = 0; i < j.size(); ++i) out[i] = number(j[i], what, pointer + "/" + std::to_string(i));
  } else if (j.is_object()) {
    if (!j.contains("x") || !j.contains("y")) fail(what, pointer, "an object without x or y", "{\"x\", \"y\"}");
    out[0] = number(j["x"], what, pointer + "/x");
    out[1] = number(j["y"], what, pointer + "/y");
    if (j.contains(third_key)) out[2] = number(j[third_key], what, pointer + "/" + third_key);
  } else {
    fail(what, pointer, describe(j), "a point ([x, y, ...] or {\"x\", \"y\"})");
  }
  return out;
}

const nlohmann::json& array_at(const nlohmann::json& parent, const char* key, std::string_view what,
                               const std::string& pointer) {
  const auto& j = parent[key];
  if (!j.is_array()) fail(what, pointer + "/" + key, describe(j), "an array");
  return j;
}

struct Scale {
  double sx = 1.0, sy = 1.0;
};

Scale scale_of(const nlohmann::json& message, std::string_view what) {
  if (!message.contains("normalized")) return {};
  if (!message["normalized"].is_boolean()) fail(what, "/normalized", describe(message["normalized"]), "a boolean");
  if (!message["normalized"].get<bool>()) return {};
  Scale s;
  for (const char* key : {"width", "height"}) {
    if (!message.contains(key)) fail(what, std::string("/") + key, "nothing", "the image size in pixels when normalized is true");
    const double v = number(message[key], what, std::string("/") + key);
    if (!(v > 0)) fail(what, std::string("/") + key, "the number " + message[key].dump(), "a size > 0");
    (key[0] == 'w' ? s.sx : s.sy) = v;
  }
  return s;
}

Hand parse_hand(const nlohmann::json& j, const Scale& s, std::string_view what, const std::string& pointer) {
  if (!j.is_object()) fail(what, pointer, describe(j), "a hand object");
  if (!j.contains("landmarks")) fail(what, pointer + "/landmarks", "nothing", "21 landmarks");
  const auto& points = array_at(j, "landmarks", what, pointer);
  if (points.size() != kHandLandmarks)
    fail(what, pointer + "/landmarks", describe(points), "21 landmarks (MediaPipe hand layout)");
  Hand hand;
  for (std::size_t i = 0; i < kHandLandmarks; ++i) {
    const auto p = point(points[i], "z", 0.0, what, pointer + "/landmarks/" + std::to_string(i));
    hand.landmarks[i] = {p[0] * s.sx, p[1] * s.sy, p[2] * s.sx};
  }
  if (j.contains("handedness")) {
    if (!j["handedness"].is_string()) fail(what, pointer + "/handedness", describe(j["handedness"]), "\"Left\" or \"Right\"");
    hand.handedness = j["handedness"].get<std::string>();
  }
  hand.score = score(j, what, pointer);
  return hand;
}

Body parse_body(const nlohmann::json& j, const Scale& s, std::string_view what, const std::string& pointer) {
  if (!j.is_object()) fail(what, pointer, describe(j), "a body object");
  if (!j.contains("keypoints")) fail(what, pointer + "/keypoints", "nothing", "an array of keypoints");
  const auto& points = array_at(j, "keypoints", what, pointer);
  Body body;
  body.keypoints.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string at = pointer + "/keypoints/" + std::to_string(i);
    const auto p = point(points[i], "score", 1.0, what, at);
    if (p[2] < 0.0 || p[2] > 1.0) fail(what, at, "a keypoint score of " + std::to_string(p[2]), "a score in 0..1");
    body.keypoints.push_back({p[0] * s.sx, p[1] * s.sy, p[2]});
  }
  body.score = score(j, what, pointer);
  return body;
}

}  // namespace

PoseMessage parse_pose_message(const nlohmann::json& message, std::string_view what) {
  if (!message.is_object()) fail(what, "", describe(message), "a pose message object");
  const Scale s = scale_of(message, what);
  PoseMessage out;
  if (message.contains("hands")) {
    const auto& hands = array_at(message, "hands", what, "");
    out.hands.emplace();
    for (std::size_t i = 0; i < hands.size(); ++i)
      out.hands->push_back(parse_hand(hands[i], s, what, "/hands/" + std::to_string(i)));
  }
  if (message.contains("bodies")) {
    const auto& bodies = array_at(message, "bodies", what, "");
    out.bodies.emplace();
    for (std::size_t i = 0; i < bodies.size(); ++i)
      out.bodies->push_back(parse_body(bodies[i], s, what, "/bodies/" + std::to_string(i)));
  }
  return out;
}

PoseMessage parse_pose_text(std::string_view text, std::string_view what) {
  std::vector<aura::Diagnostic> diagnostics;
  const auto parsed = json::parse_text(text, std::string(what), diagnostics);
  if (!parsed) throw PoseMessageError(diagnostics.front().to_string());
  return parse_pose_message(*parsed, what);
}

}  // namespace aura::pose
