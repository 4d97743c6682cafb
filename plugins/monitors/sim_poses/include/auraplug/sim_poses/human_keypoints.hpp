// auraplug/sim_poses/human_keypoints.hpp -- a person's keypoints in the robot base frame,
// from a simulator (the workspace twin's operator) or any 3D body tracker, for the prog
// executor's speed and separation monitoring (docs/robot.md).
//
// A message, on the wire or as a source event:
//   {"type": "human_keypoints", "t": 12.5, "frame": "robot_base",
//    "names": ["left_shoulder", ...], "points": [[x, y, z], ...]}
// at most 33 points (the MediaPipe pose landmarks), metres, one name per point; an empty
// list means that nobody is seen. It becomes the evidence
//   {"extensions": {"human_keypoints": {"t", "frame", "names", "points", "source"}}}
// (every message, moved or not: the executor needs to know the keypoints are fresh).
#pragma once

#include <nlohmann/json.hpp>

namespace aura::sim_poses {

// The evidence for `message`; throws std::invalid_argument naming the field, what was found
// and what was expected.
nlohmann::json human_keypoints_patch(const nlohmann::json& message, const char* source);

}  // namespace aura::sim_poses
