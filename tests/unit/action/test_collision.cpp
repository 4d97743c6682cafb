#include <catch2/catch.hpp>

#include <numbers>
#include <set>

#include "aura/action/collision.hpp"

using namespace aura::action;

namespace {

constexpr double kPi = std::numbers::pi;

Joints home() {
  Joints q;
  q << 0.0, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0.0;
  return q;
}

// A reaching pose: arm out in front of the base, tool down.
Joints reach() {
  Joints q;
  q << 0.0, -1.2, 1.6, -1.97, -kPi / 2, 0.0;
  return q;
}

const Capsule& link_of(const ArmCapsules& c, ArmLink link) { return c[static_cast<std::size_t>(link)]; }

SceneBox box_at(std::string name, const Eigen::Vector3d& centre, double side) {
  SceneBox b;
  b.name = std::move(name);
  b.pose.translation() = centre;
  b.size = Eigen::Vector3d::Constant(side);
  return b;
}

const std::set<std::string> kArmBodies{"base", "shoulder", "upper_arm", "forearm",
                                       "wrist_1", "wrist_2", "wrist_3", "tool"};

}  // namespace

TEST_CASE("an empty scene: the home and reaching poses are clear of the arm itself") {
  const CollisionChecker checker(CollisionScene{});
  for (const Joints& q : {home(), reach()}) {
    const CollisionReport r = checker.check(q);
    CHECK_FALSE(r.collides);
    CHECK(r.clearance > 0.0);
    CHECK(kArmBodies.count(r.body_a) == 1);
    CHECK(kArmBodies.count(r.body_b) == 1);
  }
}

TEST_CASE("a box placed on the forearm collides with it; moved away it does not") {
  const Joints q = reach();
  const ArmCapsules caps = ur5::capsules(q);
  const Capsule& forearm = link_of(caps, ArmLink::forearm);
  const Eigen::Vector3d mid = 0.5 * (forearm.a + forearm.b);

  CollisionScene scene;
  scene.boxes.push_back(box_at("crate", mid, 0.1));
  const CollisionReport hit = CollisionChecker(scene).check(q);
  CHECK(hit.collides);
  CHECK(hit.body_b == "crate");
  CHECK(hit.body_a == "forearm");
  CHECK(hit.clearance < -0.05);  // the box's half side plus the forearm's radius overlap

  // High above everything: the clearance is the gap to the arm's highest point.
  double top = -1e9;
  for (const Capsule& c : caps) top = std::max({top, c.a.z() + c.radius, c.b.z() + c.radius});
  scene.boxes[0] = box_at("crate", Eigen::Vector3d(mid.x(), mid.y(), top + 0.5), 0.1);
  const CollisionReport clear = CollisionChecker(scene).check(q);
  CHECK_FALSE(clear.collides);
  CHECK(clear.clearance > 0.0);
  CHECK(clear.clearance <= Approx(0.45).margin(1e-6));
}

TEST_CASE("the folded elbow collides with the arm itself, between non-adjacent bodies") {
  Joints q = home();
  q[2] = 3.0;  // forearm folded back onto the upper arm
  const CollisionReport r = CollisionChecker(CollisionScene{}).check(q);
  CHECK(r.collides);
  CHECK(r.clearance < 0.0);
  REQUIRE(kArmBodies.count(r.body_a) == 1);
  REQUIRE(kArmBodies.count(r.body_b) == 1);
  CHECK(r.body_a != r.body_b);
  INFO(r.body_a << " vs " << r.body_b);
  // Adjacent links are never reported.
  const std::set<std::pair<std::string, std::string>> adjacent{
      {"base", "shoulder"}, {"shoulder", "upper_arm"}, {"upper_arm", "forearm"}, {"forearm", "wrist_1"},
      {"wrist_1", "wrist_2"}, {"wrist_2", "wrist_3"}, {"wrist_3", "tool"}};
  CHECK(adjacent.count({r.body_a, r.body_b}) == 0);
}

TEST_CASE("a plane below the tool: reaching through it collides with the tool") {
  CollisionScene scene;
  scene.planes.push_back(ScenePlane{"table", Eigen::Vector3d::UnitZ(), -0.05});
  const CollisionChecker checker(scene);
  CHECK_FALSE(checker.check(home()).collides);  // the base stands in the plane but is not checked
  Joints down = reach();
  down[1] = -0.6;  // shoulder lowered: the tool goes below z = -0.05
  const CollisionReport r = checker.check(down);
  CHECK(r.collides);
  CHECK(r.body_b == "table");
}

TEST_CASE("a held object is checked against the scene under its own name") {
  const Joints q = reach();
  HeldObject held;
  held.name = "cup";
  held.size = Eigen::Vector3d(0.06, 0.06, 0.10);
  held.offset = Eigen::Vector3d(0.0, 0.0, 0.25);  // beyond the tool's 0.16 m
  // A small block just beyond the tool tip (0.16 m + 0.05 m radius), inside the cup's
  // reach (0.20 .. 0.30 m along the tool).
  const Eigen::Vector3d at = ur5::forward(q) * Eigen::Vector3d(0.0, 0.0, 0.31);

  CollisionScene scene;
  scene.boxes.push_back(box_at("shelf", at, 0.04));
  CollisionChecker checker(scene);
  CHECK_FALSE(checker.check(q).collides);  // the empty gripper clears the shelf
  checker.set_held(held);
  const CollisionReport r = checker.check(q);
  CHECK(r.collides);
  CHECK(r.body_a == "cup");
  CHECK(r.body_b == "shelf");
  checker.set_held(std::nullopt);
  CHECK_FALSE(checker.check(q).collides);
}

TEST_CASE("allowed pairs are not checked") {
  const Joints q = reach();
  const ArmCapsules caps = ur5::capsules(q);
  const Capsule& forearm = link_of(caps, ArmLink::forearm);
  CollisionScene scene;
  scene.boxes.push_back(box_at("mold", 0.5 * (forearm.a + forearm.b), 0.1));
  scene.allowed.emplace_back("mold", "forearm");
  scene.allowed.emplace_back("upper_arm", "mold");
  scene.allowed.emplace_back("wrist_1", "mold");
  const CollisionReport r = CollisionChecker(scene).check(q);
  CHECK_FALSE(r.collides);
}

TEST_CASE("a segment through a wall collides between its clear ends") {
  Joints q0 = reach();
  q0[0] = -0.8;
  Joints q1 = reach();
  q1[0] = 0.8;
  // A wall in front of the base, where the arm points at q = 0.
  const Eigen::Vector3d tip = ur5::forward(reach()).translation();
  CollisionScene scene;
  SceneBox wall;
  wall.name = "wall";
  wall.pose.translation() = Eigen::Vector3d(tip.x(), tip.y(), tip.z() + 0.3);
  wall.size = Eigen::Vector3d(0.05, 0.02, 0.4);
  scene.boxes.push_back(wall);
  const CollisionChecker checker(scene);
  REQUIRE_FALSE(checker.check(q0).collides);
  REQUIRE_FALSE(checker.check(q1).collides);
  const SegmentReport s = checker.check_segment(q0, q1);
  CHECK(s.collides);
  CHECK(s.t > 0.2);
  CHECK(s.t < 0.8);
  CHECK(s.closest.body_b == "wall");
  CHECK(s.samples >= 2);
  CHECK(s.samples <= checker.segment_steps(q0, q1) + 1);

  // Without the wall the whole segment is checked, with fewer samples than the worst case.
  const CollisionChecker empty(CollisionScene{});
  const SegmentReport free = empty.check_segment(q0, q1);
  CHECK_FALSE(free.collides);
  CHECK(free.samples >= 2);
  CHECK(free.samples <= empty.segment_steps(q0, q1) + 1);
}

TEST_CASE("the worst-case step count bounds every arm point's motion by the resolution") {
  const CollisionChecker checker(CollisionScene{}, CollisionOptions{0.0, 0.01});
  Joints q0 = reach();
  Joints q1 = q0;
  q1[0] += 1.0;
  q1[2] -= 0.5;
  const int n = checker.segment_steps(q0, q1);
  REQUIRE(n > 1);
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const Joints a = q0 + (q1 - q0) * (static_cast<double>(k) / n);
    const Joints b = q0 + (q1 - q0) * (static_cast<double>(k + 1) / n);
    const ArmCapsules ca = ur5::capsules(a), cb = ur5::capsules(b);
    for (std::size_t i = 0; i < ca.size(); ++i)
      worst = std::max({worst, (ca[i].a - cb[i].a).norm(), (ca[i].b - cb[i].b).norm()});
  }
  CHECK(worst <= 0.01);
}
