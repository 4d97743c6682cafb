#include <catch2/catch.hpp>

#include <numbers>

#include "aura/action/arm_model.hpp"

using namespace aura::action;

namespace {

const Capsule& link_of(const ArmCapsules& c, ArmLink link) { return c[static_cast<std::size_t>(link)]; }

}  // namespace

TEST_CASE("the arm's frames end at the flange pose forward() gives") {
  Joints q;
  q << 0.3, -1.1, 1.4, -0.9, 1.2, 0.4;
  const auto frames = ur5::joint_frames(q);
  CHECK(frames[0].isApprox(Eigen::Isometry3d::Identity()));
  CHECK((frames[6].matrix() - ur5::forward(q).matrix()).norm() < 1e-12);
}

TEST_CASE("the capsules chain from the base to the tool tip") {
  Joints q;
  q << 0.3, -1.1, 1.4, -0.9, 1.2, 0.4;
  const ToolVolume tool{0.2, 0.04};
  const ArmCapsules c = ur5::capsules(q, tool);
  CHECK(link_of(c, ArmLink::base).a.norm() == 0.0);
  CHECK(link_of(c, ArmLink::base).b.z() == Approx(ur5::d1));
  // Consecutive links share their joint point, except the elbow's step back.
  CHECK((link_of(c, ArmLink::shoulder).b - link_of(c, ArmLink::upper_arm).a).norm() < 1e-12);
  CHECK((link_of(c, ArmLink::forearm).b - link_of(c, ArmLink::wrist_1).a).norm() < 1e-12);
  CHECK((link_of(c, ArmLink::wrist_3).b - ur5::forward(q).translation()).norm() < 1e-12);
  CHECK((link_of(c, ArmLink::upper_arm).b - link_of(c, ArmLink::upper_arm).a).norm() == Approx(-ur5::a2));
  const Capsule& t = link_of(c, ArmLink::tool);
  CHECK((t.b - t.a).norm() == Approx(0.2));
  CHECK(t.radius == 0.04);
  CHECK(t.name == "tool");
}

TEST_CASE("point to capsule distance") {
  const Capsule c{"x", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), 0.1};
  CHECK(distance_to_capsule(Eigen::Vector3d(0.5, 1.0, 0.0), c) == Approx(0.9));
  CHECK(distance_to_capsule(Eigen::Vector3d(2.0, 0.0, 0.0), c) == Approx(0.9));
  CHECK(distance_to_capsule(Eigen::Vector3d(-1.0, 0.0, 0.0), c) == Approx(0.9));
  CHECK(distance_to_capsule(Eigen::Vector3d(0.5, 0.05, 0.0), c) == Approx(-0.05));
  const Capsule point{"p", Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, 1, 1), 0.0};
  CHECK(distance_to_capsule(Eigen::Vector3d(1, 1, 2), point) == Approx(1.0));
}
