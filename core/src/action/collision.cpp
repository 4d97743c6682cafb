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

// A checked pair: arm body `a` (ArmLink index, or kHeld) against arm body `b` or, when
// `scene`, scene object `b`.
struct Pair {
  std::size_t a = 0;
  std::size_t b = 0;
  bool scene = false;
};

constexpr std::size_t kHeld = kArmCapsuleCount;

// How many joints (from the base) move body i: joint k moves every body after it.
constexpr std::size_t joints_moving(std::size_t body) { return std::min<std::size_t>(body, 6); }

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
  std::vector<Pair> pairs;
  std::array<double, kArmCapsuleCount> lengths{};  // capsule segment lengths (constant)
  std::array<double, 6> lever{};

  // The arm's bodies as FCL objects, placed by place(); one set per query (thread-safety).
  using Bodies = std::vector<fcl::CollisionObjectd>;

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

  std::string_view other_name(const Pair& p) const { return p.scene ? std::string_view(objects[p.b].name) : body_name(p.b); }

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
    for (auto& o : objects) o.object.computeAABB();
    refresh();
  }

  // The pairs to check and the levers, after the scene or the held object changed.
  void refresh() {
    pairs.clear();
    const std::size_t bodies = scene.held ? kArmCapsuleCount + 1 : kArmCapsuleCount;
    for (std::size_t i = 0; i < bodies; ++i) {
      for (std::size_t j = i + 1; j < bodies; ++j) {
        const bool checked = j == kHeld ? i < static_cast<std::size_t>(ArmLink::wrist_2) : self_pair_checked(i, j);
        if (checked && !is_allowed(body_name(i), body_name(j))) pairs.push_back({i, j, false});
      }
      if (i == kBase) continue;  // bolted to its mount
      for (std::size_t o = 0; o < objects.size(); ++o)
        if (!is_allowed(body_name(i), objects[o].name)) pairs.push_back({i, o, true});
    }
    const ArmCapsules caps = ur5::capsules(Joints::Zero(), scene.tool);
    for (std::size_t i = 0; i < kArmCapsuleCount; ++i) {
      double length = (caps[i].b - caps[i].a).norm();
      if (i == static_cast<std::size_t>(ArmLink::tool) && length > caps[i].radius) length -= caps[i].radius;
      lengths[i] = std::max(length, 1e-9);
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

  Bodies make_bodies() const {
    Bodies out;
    const ArmCapsules caps = ur5::capsules(Joints::Zero(), scene.tool);
    for (std::size_t i = 0; i < kArmCapsuleCount; ++i)
      out.emplace_back(std::make_shared<fcl::Capsuled>(caps[i].radius, lengths[i]));
    if (scene.held) out.emplace_back(std::make_shared<fcl::Boxd>(scene.held->size));
    return out;
  }

  // Places the arm's bodies (and the held object) at q.
  void place(const Joints& q, Bodies& bodies) const {
    const ArmCapsules caps = ur5::capsules(q, scene.tool);
    for (std::size_t i = 0; i < kArmCapsuleCount; ++i) {
      const Eigen::Vector3d axis = caps[i].b - caps[i].a;
      const double n = axis.norm();
      const Eigen::Vector3d dir = n > 1e-12 ? Eigen::Vector3d(axis / n) : Eigen::Vector3d::UnitZ();
      bodies[i].setTransform(capsule_transform(caps[i].a, caps[i].a + lengths[i] * dir));
      bodies[i].computeAABB();
    }
    if (scene.held) {
      const Eigen::Isometry3d flange = ur5::forward(q);
      fcl::Transform3d t = flange;
      t.translation() = flange * scene.held->offset;
      bodies[kHeld].setTransform(t);
      bodies[kHeld].computeAABB();
    }
  }

  double pair_clearance(const Bodies& bodies, const Pair& p) const {
    return clearance(bodies[p.a], p.scene ? objects[p.b].object : bodies[p.b]);
  }

  CollisionReport report(const Pair& p, double c) const {
    return CollisionReport{c < options.margin, std::string(body_name(p.a)), std::string(other_name(p)), c};
  }

  CollisionReport check(const Joints& q) const {
    Bodies bodies = make_bodies();
    place(q, bodies);
    CollisionReport best;
    best.clearance = std::numeric_limits<double>::infinity();
    for (const Pair& p : pairs) {
      const double c = pair_clearance(bodies, p);
      if (c < best.clearance) best = report(p, c);
    }
    best.collides = best.clearance < options.margin;
    return best;
  }

  // Upper bound on how far body i moves per unit of dq.
  double body_rate(std::size_t body, const Joints& dq) const {
    double s = 0.0;
    for (std::size_t j = 0; j < joints_moving(body); ++j) s += lever[j] * std::abs(dq[static_cast<Eigen::Index>(j)]);
    return s;
  }

  // The largest displacement of any arm point over joint step dq.
  double sweep(const Joints& dq) const {
    double s = 0.0;
    for (int j = 0; j < 6; ++j) s += lever[static_cast<std::size_t>(j)] * std::abs(dq[j]);
    return s;
  }

  SegmentReport check_path(const std::vector<Joints>& waypoints) const;
};

// Conservative advancement, pair by pair. Each pair keeps the clearance it had when last
// measured; the bodies' motion since (body_rate along the path) lowers that bound. A pair
// is measured again only when its bound comes within 2 * resolution of the margin, and the
// next sample is where some pair's bound could reach the margin -- but at least where the
// fastest point has moved `resolution`. Across a waypoint the advance carries over; the
// last waypoint is always a sample.
SegmentReport CollisionChecker::Impl::check_path(const std::vector<Joints>& waypoints) const {
  SegmentReport out;
  out.closest.clearance = std::numeric_limits<double>::infinity();
  if (waypoints.empty()) return out;
  const double resolution = std::max(options.resolution, 1e-4);
  const std::size_t n = waypoints.size();
  const double pieces = static_cast<double>(std::max<std::size_t>(n - 1, 1));
  Bodies bodies = make_bodies();
  std::vector<double> bound(pairs.size(), -std::numeric_limits<double>::infinity());
  std::array<double, kArmCapsuleCount + 1> moved{};  // each body's travel bound since the start
  std::vector<std::array<double, 2>> moved_at(pairs.size());  // bodies' travel at the pair's last measurement
  std::vector<double> measured(pairs.size(), 0.0);

  auto sample = [&](const Joints& q, double fraction) {
    place(q, bodies);
    ++out.samples;
    CollisionReport best;
    best.clearance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const Pair& p = pairs[i];
      const double travel = (moved[p.a] - moved_at[i][0]) + (p.scene ? 0.0 : moved[p.b] - moved_at[i][1]);
      bound[i] = measured[i] - travel;
      if (out.samples == 1 || bound[i] < options.margin + 2.0 * resolution) {
        measured[i] = pair_clearance(bodies, p);
        moved_at[i] = {moved[p.a], p.scene ? 0.0 : moved[p.b]};
        bound[i] = measured[i];
      }
      if (bound[i] < best.clearance) best = report(p, bound[i]);
    }
    best.collides = best.clearance < options.margin;
    if (best.clearance < out.closest.clearance || best.collides) {
      out.closest = best;
      out.t = fraction;
      out.q = q;
    }
    out.collides = best.collides;
    return best.collides;
  };
  if (sample(waypoints[0], 0.0) || n == 1) return out;
  std::size_t k = 0;  // current piece, waypoints[k] .. waypoints[k + 1]
  double t = 0.0;     // position in it
  while (true) {
    // How far (in units of the fastest point's travel) before some pair could reach the margin.
    double slack = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pairs.size(); ++i) slack = std::min(slack, 0.5 * (bound[i] - options.margin));
    double advance = std::max(resolution, slack);
    while (k + 1 < n) {
      const Joints dq = waypoints[k + 1] - waypoints[k];
      const double total = sweep(dq);
      const double left = (1.0 - t) * total;
      const double step = std::min(advance, left);
      if (total > 0.0)
        for (std::size_t b = 0; b < moved.size(); ++b) moved[b] += body_rate(std::min(b, kHeld), dq) * (step / total);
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
  impl_->refresh();
}

CollisionReport CollisionChecker::check(const Joints& q) const { return impl_->check(q); }

int CollisionChecker::segment_steps(const Joints& q0, const Joints& q1) const {
  const double resolution = std::max(impl_->options.resolution, 1e-4);
  return std::max(1, static_cast<int>(std::ceil(impl_->sweep(q1 - q0) / resolution)));
}

SegmentReport CollisionChecker::check_segment(const Joints& q0, const Joints& q1) const {
  return impl_->check_path({q0, q1});
}

SegmentReport CollisionChecker::check_path(const std::vector<Joints>& waypoints) const {
  return impl_->check_path(waypoints);
}

}  // namespace aura::action
