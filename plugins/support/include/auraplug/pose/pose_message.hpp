// auraplug/pose/pose_message.hpp -- hand landmarks and body keypoints as one message.
//
// The same JSON comes from a recorded episode (an events.jsonl line of type
// "hand_landmarks" or "body_keypoints") and from the pose service's answer:
//
//   {"hands":  [{"landmarks": [[x, y, z], ... 21 points, MediaPipe hand order],
//                "handedness": "Right", "score": 0.97}],
//    "bodies": [{"keypoints": [[x, y, score], ...], "score": 0.9}],
//    "normalized": false, "width": 1280, "height": 720}
//
// A point is [x, y], [x, y, third] or {"x":, "y":, "z"|"score":}; for hands the third value
// is depth, for body keypoints a visibility score (default 1). Coordinates are pixels, or
// 0..1 of the image when "normalized" is true (then "width" and "height" are required and
// the parser scales to pixels). Either list may be absent (that part is not reported) or
// empty (nothing seen).
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::pose {

// A bad message: what() names the JSON pointer, what was found and what was expected.
class PoseMessageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct Point {
  double x = 0.0, y = 0.0, z = 0.0;
};

inline constexpr std::size_t kHandLandmarks = 21;

struct Hand {
  std::array<Point, kHandLandmarks> landmarks{};
  std::string handedness;  // "Left", "Right" or "" when not given
  double score = 1.0;
};

struct Keypoint {
  double x = 0.0, y = 0.0, score = 1.0;
};

struct Body {
  std::vector<Keypoint> keypoints;
  double score = 1.0;
};

struct PoseMessage {
  std::optional<std::vector<Hand>> hands;
  std::optional<std::vector<Body>> bodies;
};

// Parses a message; throws PoseMessageError. `what` prefixes the error ("event", "pose service").
PoseMessage parse_pose_message(const nlohmann::json& message, std::string_view what);
PoseMessage parse_pose_text(std::string_view text, std::string_view what);

// MediaPipe hand landmark indices.
namespace landmark {
inline constexpr int wrist = 0;
inline constexpr int thumb_cmc = 1, thumb_mcp = 2, thumb_ip = 3, thumb_tip = 4;
inline constexpr int index_mcp = 5, middle_mcp = 9, ring_mcp = 13, pinky_mcp = 17;
}  // namespace landmark

}  // namespace aura::pose
