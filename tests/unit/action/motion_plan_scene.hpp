// The planning test scene (test_motion_plan.cpp, bench_motion_plan.cpp): a table top at
// z = 0 and a 0.4 m pillar on it in front of the UR5 (-x, the side the arm reaches to at
// q1 = 0). q0 and q1 reach down on either side of it (joint 1 at -1 and +1 rad); the
// straight joint move between them sweeps the wrist and tool through the pillar.
#pragma once

#include <numbers>

#include "aura/action/collision.hpp"

namespace aura::action::test {

inline CollisionScene pillar_scene() {
  CollisionScene scene;
  SceneBox pillar;
  pillar.name = "pillar";
  pillar.pose.translation() = Eigen::Vector3d(-0.60, 0.0, 0.20);
  pillar.size = Eigen::Vector3d(0.30, 0.24, 0.40);
  scene.boxes.push_back(pillar);
  ScenePlane table;
  table.name = "table";
  table.normal = Eigen::Vector3d::UnitZ();
  table.offset = 0.0;
  scene.planes.push_back(table);
  return scene;
}

inline Joints reaching_down(double base) {
  Joints q;
  q << base, -1.2, 1.6, -1.97, -std::numbers::pi / 2, 0.0;
  return q;
}

inline Joints pillar_q0() { return reaching_down(-1.0); }
inline Joints pillar_q1() { return reaching_down(1.0); }
// The wrist and tool inside the pillar.
inline Joints inside_pillar() { return reaching_down(0.0); }

}  // namespace aura::action::test
