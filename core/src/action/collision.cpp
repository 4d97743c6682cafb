#include "aura/action/collision.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

namespace aura::action {

namespace {

constexpr std::size_t kBase = static_cast<std::size_t>(ArmLink::base);

// Arm body pairs never checked for self collision: neighbours along the chain, and the
// pairs that touch by construction through a short link between them, at every
// configuration (measured: base and upper_arm 0.001 m apart around the shoulder's 0.136 m
// offset; forearm and wrist_2 overlap 0.002 m around wrist_1; wrist_1 and wrist_3 are
// 0.005 m apart around wrist_2; wrist_2 and tool overlap 0.013 m around wrist_3).
constexpr std::array<std::pair<ArmLink, ArmLink>, 4> kSelfPairsSkipped{{
    {ArmLink::base, ArmLink::upper_arm},
    {ArmLink::forearm, ArmLink::wrist_2},
    {ArmLink::wrist_1, ArmLink::wrist_3},
    {ArmLink::wrist_2, ArmLink::tool},
}};

// A plane's solid side as an FCL box this thick and wide (FCL's half-space has no distance
// query): far larger than the UR5's 0.85 m reach.
constexpr double kPlaneSlabThickness = 4.0;
constexpr double kPlaneSlabWidth = 20.0;

bool self_pair_checked(std::size_t i, std::size_t j) {
  if (i > j) std::swap(i, j);
  if (j == i + 1) return false;
  for (const auto& [a, b] : kSelfPairsSkipped)
    if (static_cast<std::size_t>(a) == i && static_cast<std::size_t>(b) == j) return false;
  return true;
}

// The transform taking an FCL capsule (centred, along z) onto the segment a..b.
fcl::Transform3d capsule_transform(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  const Eigen::Vector3d axis = b - a;
  if (axis.norm() > 1e-12)
    t.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized()).toRotationMatrix();
  t.translation() = 0.5 * (a + b);
  return t;
}

fcl::Transform3d plane_slab_transform(const ScenePlane& plane, const Eigen::Vector3d& normal) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal).toRotationMatrix();
  t.translation() = (plane.offset - 0.5 * kPlaneSlabThickness) * normal;
  return t;
}

// Clearance of two placed shapes: the distance, or minus the penetration depth.
double clearance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  const double d = fcl::distance(&a, &b, request, result);
  if (d > 0.0) return d;
  fcl::CollisionRequestd crequest(1, true);
  fcl::CollisionResultd cresult;
  fcl::collide(&a, &b, crequest, cresult);
  if (!cresult.isCollision()) return 0.0;  // touching
  double depth = 0.0;
  for (std::size_t i = 0; i < cresult.numContacts(); ++i)
    depth = std::max(depth, cresult.getContact(i).penetration_depth);
  return -depth;
}

struct SceneObject {
  std::string name;
  fcl::CollisionObjectd object;
};

}  // namespace

std::vector<std::string> CollisionScene::object_names() const {
  std::vector<std::string> out;
  for (const auto& b : boxes) out.push_back(b.name);
  for (const auto& c : cylinders) out.push_back(c.name);
  for (const auto& p : planes) out.push_back(p.name);
  return out;
}

struct CollisionChecker::Impl {
  CollisionScene scene;
  CollisionOptions options;
  std::vector<SceneObject> objects;
  // allowed_[body][object]: body is an arm link index or kArmCapsuleCount (held object).
  std::vector<std::array<bool, kArmCapsuleCount + 1>> allowed;
  std::array<double, 6> lever{};

  bool is_allowed(std::string_view a, std::string_view b) const {
    for (const auto& [x, y] : scene.allowed)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  }

  std::string_view body_name(std::size_t body) const {
    static constexpr std::array<std::string_view, kArmCapsuleCount> kNames{
        "base", "shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3", "tool"};
    return body < kArmCapsuleCount ? kNames[body] : std::string_view(scene.held->name);
  }

  void build() {
    objects.clear();
    for (const auto& b : scene.boxes)
      objects.push_back({b.name, fcl::CollisionObjectd(std::make_shared<fcl::Boxd>(b.size), b.pose)});
    for (const auto& c : scene.cylinders)
      objects.push_back(
          {c.name, fcl::CollisionObjectd(std::make_shared<fcl::Cylinderd>(c.radius, c.height), c.pose)});
    for (const auto& p : scene.planes) {
      const Eigen::Vector3d n = p.normal.norm() > 0.0 ? p.normal.normalized() : Eigen::Vector3d::UnitZ();
      auto slab = std::make_shared<fcl::Boxd>(kPlaneSlabWidth, kPlaneSlabWidth, kPlaneSlabThickness);
      objects.push_back({p.name, fcl::CollisionObjectd(slab, plane_slab_transform(p, n))});
    }
    refresh_allowed();
  }

  void refresh_allowed() {
    allowed.assign(objects.size(), {});
    for (std::size_t o = 0; o < objects.size(); ++o) {
      for (std::size_t body = 0; body <= kArmCapsuleCount; ++body) {
        if (body == kArmCapsuleCount && !scene.held) continue;
        allowed[o][body] = body == kBase || is_allowed(body_name(body), objects[o].name);
      }
    }
    // Joint j's lever: a bound on the distance from its axis to any body it carries, summed
    // along the chain (DH lengths and the shoulder/elbow offsets, rounded up).
    const double held = scene.held ? scene.held->offset.norm() + 0.5 * scene.held->size.norm() : 0.0;
    const double outer = std::max(scene.tool.length, held) + std::max(0.075, scene.tool.radius);
    lever[5] = ur5::d6 + outer;
    lever[4] = ur5::d5 + lever[5];
    lever[3] = ur5::d4 + 0.02 + lever[4];
    lever[2] = -ur5::a3 + 0.13585 + 0.1197 + lever[3];
    lever[1] = -ur5::a2 + lever[2];
    lever[0] = lever[1];
  }

  // Places the arm's bodies (and the held object) at q; fills `bodies` in ArmLink order.
  void place(const Joints& q, std::vector<fcl::CollisionObjectd>& bodies) const {
    const ArmCapsules caps = ur5::capsules(q, scene.tool);
    bodies.clear();
    for (Capsule c : caps) {
      if (c.name == "tool") {  // the rounded end at the fingertips
        const double length = (c.b - c.a).norm();
        if (length > c.radius) c.b = c.a + (c.b - c.a) * ((length - c.radius) / length);
      }
      bodies.emplace_back(std::make_shared<fcl::Capsuled>(c.radius, std::max((c.b - c.a).norm(), 1e-9)),
                          capsule_transform(c.a, c.b));
    }
    if (scene.held) {
      const Eigen::Isometry3d flange = ur5::forward(q);
      fcl::Transform3d t = flange;
      t.translation() = flange * scene.held->offset;
      bodies.emplace_back(std::make_shared<fcl::Boxd>(scene.held->size), t);
    }
  }

  CollisionReport check(const Joints& q) const {
    std::vector<fcl::CollisionObjectd> bodies;
    place(q, bodies);
    CollisionReport best;
    best.clearance = std::numeric_limits<double>::infinity();
    auto consider = [&](std::size_t body, std::string_view other, double c) {
      if (c < best.clearance) {
        best.clearance = c;
        best.body_a = std::string(body_name(body));
        best.body_b = std::string(other);
      }
    };
    const std::size_t held_index = kArmCapsuleCount;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        if (j == held_index) {
          if (i >= static_cast<std::size_t>(ArmLink::wrist_2)) continue;
        } else if (!self_pair_checked(i, j)) {
          continue;
        }
        if (is_allowed(body_name(i), body_name(j))) continue;
        consider(i, body_name(j), clearance(bodies[i], bodies[j]));
      }
      for (std::size_t o = 0; o < objects.size(); ++o)
        if (!allowed[o][i]) consider(i, objects[o].name, clearance(bodies[i], objects[o].object));
    }
    best.collides = best.clearance < options.margin;
    return best;
  }

  // The largest displacement of any arm point over joint step dq.
  double sweep(const Joints& dq) const {
    double s = 0.0;
    for (int j = 0; j < 6; ++j) s += lever[static_cast<std::size_t>(j)] * std::abs(dq[j]);
    return s;
  }
};

CollisionChecker::CollisionChecker(CollisionScene scene, CollisionOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->scene = std::move(scene);
  impl_->options = options;
  impl_->build();
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

const CollisionScene& CollisionChecker::scene() const { return impl_->scene; }
const CollisionOptions& CollisionChecker::options() const { return impl_->options; }

void CollisionChecker::set_held(std::optional<HeldObject> held) {
  impl_->scene.held = std::move(held);
  impl_->refresh_allowed();
}

CollisionReport CollisionChecker::check(const Joints& q) const { return impl_->check(q); }

int CollisionChecker::segment_steps(const Joints& q0, const Joints& q1) const {
  const double resolution = std::max(impl_->options.resolution, 1e-4);
  return std::max(1, static_cast<int>(std::ceil(impl_->sweep(q1 - q0) / resolution)));
}

SegmentReport CollisionChecker::check_segment(const Joints& q0, const Joints& q1) const {
  return check_path({q0, q1});
}

SegmentReport CollisionChecker::check_path(const std::vector<Joints>& waypoints) const {
  // Conservative advancement: from a sample of clearance c, the next sample is where no
  // arm point has moved more than max(resolution, (c - margin) / 2) -- two arm bodies
  // approach each other at most twice as fast as any point moves. The advance carries on
  // across waypoints; the last waypoint is always checked.
  SegmentReport out;
  out.closest.clearance = std::numeric_limits<double>::infinity();
  if (waypoints.empty()) return out;
  const double resolution = std::max(impl_->options.resolution, 1e-4);
  const std::size_t n = waypoints.size();
  const double pieces = static_cast<double>(std::max<std::size_t>(n - 1, 1));
  double last_clearance = 0.0;
  auto sample = [&](const Joints& q, double fraction) {
    const CollisionReport r = impl_->check(q);
    ++out.samples;
    last_clearance = r.clearance;
    if (r.clearance < out.closest.clearance || r.collides) {
      out.closest = r;
      out.t = fraction;
      out.q = q;
    }
    out.collides = r.collides;
    return r.collides;
  };
  if (sample(waypoints[0], 0.0) || n == 1) return out;
  std::size_t k = 0;  // current piece, waypoints[k] .. waypoints[k + 1]
  double t = 0.0;     // position in it
  while (true) {
    double advance = std::max(resolution, 0.5 * (last_clearance - impl_->options.margin));
    while (k + 1 < n) {
      const double total = impl_->sweep(waypoints[k + 1] - waypoints[k]);
      const double left = (1.0 - t) * total;
      if (advance < left) {
        t += advance / total;
        break;
      }
      advance -= left;
      ++k;
      t = 0.0;
    }
    if (k + 1 >= n) {
      sample(waypoints.back(), 1.0);
      return out;
    }
    if (sample(waypoints[k] + t * (waypoints[k + 1] - waypoints[k]), (static_cast<double>(k) + t) / pieces)) return out;
  }
}

}  // namespace aura::action
