// aura/action/collision.hpp -- collision checking of the UR5 against itself and a static
// scene, with FCL (the Flexible Collision Library; no geometry maths of our own).
//
// CollisionScene is a value: named boxes, cylinders and planes in the robot base frame, the
// tool volume on the flange, and optionally a held object attached to the flange. The arm's
// bodies are the capsules of arm_model.hpp (ur5::capsules) and their names, except that the
// tool capsule is shortened by its radius so that its rounded end is at the fingertips
// (tool.length from the flange), not a radius beyond them.
//
// CollisionChecker is built once from a scene (the static objects become FCL objects then)
// and answers, for a joint configuration q:
//   - self collision between non-adjacent arm bodies (pairs that touch by construction at a
//     joint are never checked; see kSelfPairsSkipped in collision.cpp),
//   - arm bodies and the held object vs every scene object (the base body, bolted to its
//     mount, is not checked against the scene; a scene may allow more pairs by name),
// reporting the closest pair of bodies and their clearance: the minimum distance in metres,
// or minus the penetration depth when they overlap. A configuration collides when some
// checked pair's clearance is below `margin` (0 = touching).
//
// check_segment() checks the joint-space straight line q0 -> q1 at samples chosen so that
// no collision between them is missed by more than `resolution`. L_j bounds the distance
// from joint j's axis to any body it carries (kinematic chain lengths plus the tool and the
// held object), so a joint step dq moves no arm point more than sweep(dq) = sum_j L_j |dq_j|.
// From a sample of clearance c the next sample is where sweep reaches
// max(resolution, (c - margin) / 2) (conservative advancement: two arm bodies close at most
// twice as fast as one point moves). Hence a segment reported free keeps a clearance of at
// least margin - resolution everywhere between its samples, and the check takes at most segment_steps() + 1 = ceil(sweep(q1 - q0) / resolution) + 1 samples (fewer in open
// space). Default resolution 0.01 m.
//
// Not a certified safety function: an approximation for refusing programs that would hit
// the modelled scene. Thread-safe for concurrent const calls on one checker.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "aura/action/arm_model.hpp"
#include "aura/action/kinematics.hpp"

namespace aura::action {

// A box of full side lengths `size`, centred at `pose` (base frame).
struct SceneBox {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

// A cylinder of `radius` and full `height` along pose's z axis, centred at `pose`.
struct SceneCylinder {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double radius = 0.0;
  double height = 0.0;
};

// The half-space below a plane: points x with normal . x < offset are solid (normal is
// normalised by the checker). A floor 2 cm below the base: normal (0,0,1), offset -0.02.
struct ScenePlane {
  std::string name;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
};

// An object held in the gripper: a box of `size` centred at `offset` in the flange frame
// (z along the tool). It is checked against the scene and the arm bodies it does not touch
// by construction (wrist_2, wrist_3 and tool are skipped).
struct HeldObject {
  std::string name = "held_object";
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  Eigen::Vector3d offset = Eigen::Vector3d(0.0, 0.0, 0.13);  // between the fingers, 5 mm above their tips
};

struct CollisionScene {
  std::vector<SceneBox> boxes;
  std::vector<SceneCylinder> cylinders;
  std::vector<ScenePlane> planes;
  ToolVolume tool;
  std::optional<HeldObject> held;
  // Body-name pairs (either order) never checked, e.g. {"tool", "mold"} for a tool that
  // works inside the mold. Names are arm bodies (arm_model.hpp), the held object's name or
  // scene object names.
  std::vector<std::pair<std::string, std::string>> allowed;

  // Every scene object's name, boxes then cylinders then planes.
  std::vector<std::string> object_names() const;
};

// The closest checked pair of bodies at one configuration.
struct CollisionReport {
  bool collides = false;
  std::string body_a;        // an arm body or the held object
  std::string body_b;        // an arm body (self collision) or a scene object
  double clearance = 0.0;    // m: distance, or -penetration depth; +inf when nothing is checked
};

struct SegmentReport {
  bool collides = false;
  CollisionReport closest;   // at the sample of least clearance (the first colliding one)
  double t = 0.0;            // that sample's fraction of the segment, [0, 1]
  Joints q = Joints::Zero(); // that sample's configuration
  int samples = 0;           // configurations checked
};

struct CollisionOptions {
  double margin = 0.0;        // m: a pair collides when its clearance < margin
  double resolution = 0.01;   // m: largest motion of any arm point between segment samples
};

class CollisionChecker {
 public:
  explicit CollisionChecker(CollisionScene scene, CollisionOptions options = {});
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  const CollisionScene& scene() const;
  const CollisionOptions& options() const;

  // Attach (or, with nullopt, release) the held object; the static scene is kept.
  void set_held(std::optional<HeldObject> held);

  CollisionReport check(const Joints& q) const;
  // Stops at the first colliding sample.
  SegmentReport check_segment(const Joints& q0, const Joints& q1) const;
  // The polyline through `waypoints` (at least one), each piece as check_segment checks it;
  // t is the fraction of the pieces (piece k of n spans [k/n, (k+1)/n]).
  SegmentReport check_path(const std::vector<Joints>& waypoints) const;
  // The number of steps check_segment takes for q0 -> q1 (>= 1; samples = steps + 1).
  int segment_steps(const Joints& q0, const Joints& q1) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::action
