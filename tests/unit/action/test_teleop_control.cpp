// TeleopController: twists to DLS joint velocities within the limits, the deadman and the
// input timeout, alone and driving the simulated UR5 period by period.
#include <catch2/catch.hpp>

#include <functional>
#include <string>
#include <vector>

#include "aura/action/sim_robot.hpp"
#include "aura/action/teleop_control.hpp"

using namespace aura::action;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriodNs = 8 * kMs;
constexpr double kDt = 0.008;

Joints home() { return SimConfig{}.initial_joints; }
// Away from singularities (smallest singular value of J about 0.2) and from the joint limits.
const Joints kWorking = (Joints() << 0.3, -1.2, 1.4, -1.8, -1.5708, 0.2).finished();

Twist twist(double vx, double vy, double vz, double wx = 0, double wy = 0, double wz = 0) {
  return (Twist() << vx, vy, vz, wx, wy, wz).finished();
}

RobotState at_rest(const Joints& q) {
  RobotState s;
  s.joints = q;
  return s;
}

TeleopInput held(const Twist& v, std::int64_t time_ns) { return {v, true, time_ns}; }

// The default box, precise DLS.
TeleopLimits precise_box() {
  TeleopLimits l;
  l.damping = 1e-3;
  return l;
}

double relative_error(const Joints& q, const Joints& qd, const Twist& v) {
  return (ur5::jacobian(q) * qd - v).norm() / v.norm();
}

// |cos| of the angle between two joint velocities.
double alignment(const Joints& a, const Joints& b) { return std::abs(a.normalized().dot(b.normalized())); }

// The simulated arm under the controller: each period syncs the arm, steps the controller
// and applies its command, as an executor would.
struct Cell {
  SimulatedUr5 sim{SimConfig{}, 0};
  TeleopController teleop;
  std::int64_t now = 0;
  int commands = 0;  // speed_joints calls
  std::vector<RobotState> samples;

  explicit Cell(TeleopLimits limits = {}) : teleop(limits, SimConfig{}.limits) {
    sim.set_observer([this](const RobotState& s) { samples.push_back(s); });
  }
  TeleopCommand period() {
    sim.sync(now);
    const TeleopCommand c = teleop.step(sim.state(), now, kDt);
    if (c.kind == TeleopCommand::Kind::velocity) {
      sim.speed_joints(c.velocity, c.acceleration);
      ++commands;
    } else if (c.kind == TeleopCommand::Kind::stop) {
      sim.stop();
    }
    now += kPeriodNs;
    return c;
  }
};

}  // namespace

TEST_CASE("DLS tracks a twist away from singularities") {
  const Twist twists[] = {twist(0.1, 0, 0), twist(0, -0.05, 0.08), twist(0, 0, 0, 0, 0.3, 0),
                          twist(0.03, 0.02, -0.04, 0.1, -0.2, 0.15)};
  TeleopLimits precise;
  precise.damping = 1e-3;
  const TeleopController controller(precise, JointLimits::ur5());
  for (const Joints& q : {home(), kWorking}) {
    const Jacobian j = ur5::jacobian(q);
    const double sigma_min = Eigen::JacobiSVD<Jacobian>(j).singularValues().minCoeff();
    REQUIRE(sigma_min > 0.15);
    for (const Twist& v : twists) {
      CHECK(relative_error(q, damped_least_squares(j, v, 1e-3), v) < 1e-3);
      CHECK(relative_error(q, controller.desired_velocity(v, at_rest(q), kDt), v) < 1e-3);
      // The paper's lambda 0.05: within lambda^2 / (sigma_min^2 + lambda^2), a few percent here.
      const double bound = 0.05 * 0.05 / (sigma_min * sigma_min + 0.05 * 0.05);
      const double error = relative_error(q, damped_least_squares(j, v, 0.05), v);
      CHECK(error <= bound + 1e-12);
      CHECK(error < 0.06);
    }
  }
}

TEST_CASE("DLS is bounded at the wrist singularity (q5 = 0)") {
  Joints q = home();
  q[4] = 0.0;
  const Jacobian j = ur5::jacobian(q);
  Eigen::JacobiSVD<Jacobian> svd(j, Eigen::ComputeFullU);
  REQUIRE(svd.singularValues().minCoeff() < 1e-9);
  const Twist singular = 0.2 * svd.matrixU().col(5);  // the direction the arm cannot move in
  const TeleopController controller(TeleopLimits{}, JointLimits::ur5());
  for (const Twist& v : {singular, twist(0.1, 0.1, 0.1, 0.5, 0.5, 0.5), twist(0, 0, 0, 1.0, 0, 0)}) {
    const Joints raw = damped_least_squares(j, v, 0.05);
    REQUIRE(raw.allFinite());
    CHECK(raw.norm() <= v.norm() / (2 * 0.05) + 1e-9);  // sigma / (sigma^2 + lambda^2) <= 1 / (2 lambda)
    const Joints qd = controller.desired_velocity(v, at_rest(q), kDt);
    REQUIRE(qd.allFinite());
    for (int i = 0; i < 6; ++i) CHECK(std::abs(qd[i]) <= 1.05 + 1e-12);
  }
}

TEST_CASE("twist clamping and joint velocity scaling are uniform: the direction is kept") {
  const TeleopController controller(TeleopLimits{}, JointLimits::ur5());
  const RobotState s = at_rest(kWorking);
  // Linear 1 m/s is four times the maximum: the same as the clamped twist.
  CHECK((controller.desired_velocity(twist(1.0, 0, 0), s, kDt) - controller.desired_velocity(twist(0.25, 0, 0), s, kDt))
            .norm() < 1e-12);
  // Linear twice over, angular within: both halve.
  const Twist mixed = twist(0.3, 0.4, 0, 0, 0, 0.5);
  CHECK((controller.desired_velocity(mixed, s, kDt) - controller.desired_velocity(mixed * 0.5, s, kDt)).norm() < 1e-12);

  TeleopLimits slow;
  slow.joint_velocity_fraction = 0.2;  // 0.21 rad/s per joint
  const TeleopController limited(slow, JointLimits::ur5());
  const Twist v = twist(0.2, -0.1, 0.05, 0, 0, 0.4);
  const Joints raw = damped_least_squares(ur5::jacobian(kWorking), v, 0.05);
  REQUIRE(raw.cwiseAbs().maxCoeff() > 0.21);
  const Joints qd = limited.desired_velocity(v, s, kDt);
  CHECK(qd.cwiseAbs().maxCoeff() == Approx(0.21));
  CHECK(alignment(qd, raw) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("the acceleration limit: one period's change is scaled uniformly") {
  TeleopLimits limits;
  limits.joint_acceleration_fraction = 0.5;
  TeleopController controller(limits, JointLimits::ur5());
  CHECK(controller.acceleration() == Approx(0.7));
  const Twist v = twist(0.2, 0.1, -0.05);
  controller.set_input(held(v, 0));
  RobotState s = at_rest(kWorking);
  const Joints desired = controller.desired_velocity(v, s, kDt);
  const TeleopCommand first = controller.step(s, 0, kDt);
  REQUIRE(first.kind == TeleopCommand::Kind::velocity);
  CHECK(first.acceleration == Approx(0.7));
  CHECK(first.velocity.cwiseAbs().maxCoeff() == Approx(0.7 * kDt));  // from rest: a * dt on the fastest joint
  CHECK(alignment(first.velocity, desired) == Approx(1.0).epsilon(1e-12));
  // Moving along it: the next step adds a * dt again, in the same direction.
  s.moving = true;
  s.velocities = first.velocity;
  const TeleopCommand second = controller.step(s, kPeriodNs, kDt);
  CHECK((second.velocity - first.velocity).cwiseAbs().maxCoeff() == Approx(0.7 * kDt));
  CHECK(alignment(second.velocity, desired) == Approx(1.0).epsilon(1e-9));
  // At the desired velocity already: exactly it.
  s.velocities = desired;
  CHECK(controller.step(s, 2 * kPeriodNs, kDt).velocity == desired);
}

TEST_CASE("the workspace box removes the outward component, counting the braking distance") {
  const Eigen::Vector3d p = ur5::forward(kWorking).translation();
  TeleopLimits limits;
  limits.damping = 1e-3;
  limits.workspace_max.x() = p.x();  // the flange is on the +x face
  const TeleopController controller(limits, JointLimits::ur5());
  const RobotState s = at_rest(kWorking);
  std::string notes;
  const Joints out = controller.desired_velocity(twist(0.1, 0.05, 0), s, kDt, &notes);
  const Twist moved = ur5::jacobian(kWorking) * out;
  CHECK(std::abs(moved[0]) < 1e-4);            // +x removed
  CHECK(moved[1] == Approx(0.05).epsilon(1e-3));  // along the face: kept
  CHECK_THAT(notes, Catch::Contains("workspace: +x removed"));
  notes.clear();
  const Joints in = controller.desired_velocity(twist(-0.1, 0.05, 0), s, kDt, &notes);
  CHECK(relative_error(kWorking, in, twist(-0.1, 0.05, 0)) < 1e-3);  // into the box: untouched
  CHECK(notes.empty());

  // Within one period of the face (0.1 m/s * 8 ms = 0.8 mm): removed; 5 mm away at rest: kept.
  const auto vx = [&](double gap, const RobotState& state) {
    TeleopLimits near = limits;
    near.workspace_max.x() = p.x() + gap;
    const TeleopController c(near, JointLimits::ur5());
    return (ur5::jacobian(kWorking) * c.desired_velocity(twist(0.1, 0, 0), state, kDt))[0];
  };
  CHECK(std::abs(vx(0.0005, s)) < 1e-6);
  CHECK(vx(0.005, s) > 0.09);
  // Cruising at 0.1 m/s towards it, the arm needs about 1 cm to brake: removed at 5 mm too.
  RobotState cruising = s;
  cruising.moving = true;
  cruising.velocities = TeleopController(precise_box(), JointLimits::ur5()).desired_velocity(twist(0.1, 0, 0), s, kDt);
  CHECK(std::abs(vx(0.005, cruising)) < 1e-6);
  CHECK(vx(0.05, cruising) > 0.09);
}

TEST_CASE("a joint at its position limit may not move further out; the others take over") {
  JointLimits joints = JointLimits::ur5();
  joints.upper[0] = kWorking[0];
  TeleopLimits limits;
  limits.damping = 1e-3;
  const TeleopController controller(limits, joints);
  const Twist base_turn = ur5::jacobian(kWorking).col(0) * 0.2;  // what joint 1 alone at 0.2 rad/s does
  std::string notes;
  const Joints outward = controller.desired_velocity(base_turn, at_rest(kWorking), kDt, &notes);
  CHECK(outward[0] == 0.0);
  CHECK(outward.norm() > 0.0);  // the others still move the flange as well as they can
  CHECK_THAT(notes, Catch::Contains("joint 1 held at its upper limit"));
  const Joints inward = controller.desired_velocity(-base_turn, at_rest(kWorking), kDt);
  CHECK(inward[0] == Approx(-0.2).epsilon(1e-3));
}

TEST_CASE("hold at rest: no input, a zero twist, or a released deadman with nothing asked") {
  TeleopController controller(TeleopLimits{}, JointLimits::ur5());
  const RobotState s = at_rest(kWorking);
  CHECK(controller.step(s, 0, kDt).kind == TeleopCommand::Kind::hold);
  controller.set_input(held(Twist::Zero(), 0));
  CHECK(controller.step(s, kPeriodNs, kDt).kind == TeleopCommand::Kind::hold);
  controller.set_input({Twist::Zero(), false, 2 * kPeriodNs});
  CHECK(controller.step(s, 2 * kPeriodNs, kDt).kind == TeleopCommand::Kind::hold);
  CHECK_FALSE(controller.active());
  CHECK_FALSE(controller.latched());
  // A stale input never starts the arm.
  controller.set_input(held(twist(0.1, 0, 0), 3 * kPeriodNs));
  CHECK(controller.step(s, 3 * kPeriodNs + 300 * kMs, kDt).kind == TeleopCommand::Kind::hold);
  // A non-zero twist without the deadman is a stop, even at rest.
  controller.set_input({twist(0.1, 0, 0), false, 400 * kMs});
  const TeleopCommand c = controller.step(s, 400 * kMs, kDt);
  CHECK(c.kind == TeleopCommand::Kind::stop);
  CHECK(c.reason == "deadman released");
}

TEST_CASE("stale input stops the arm after the timeout, not before, and once") {
  TeleopController controller(TeleopLimits{}, JointLimits::ur5());
  controller.set_input(held(twist(0.05, 0, 0), 0));
  RobotState s = at_rest(kWorking);
  TeleopCommand c = controller.step(s, 0, kDt);
  REQUIRE(c.kind == TeleopCommand::Kind::velocity);
  s.moving = true;
  for (std::int64_t t = kPeriodNs; t <= 250 * kMs; t += kPeriodNs) {
    s.velocities = c.velocity;
    c = controller.step(s, t, kDt);
    REQUIRE(c.kind == TeleopCommand::Kind::velocity);
  }
  c = controller.step(s, 250 * kMs, kDt);  // exactly input_timeout_s old: still fresh
  CHECK(c.kind == TeleopCommand::Kind::velocity);
  c = controller.step(s, 260 * kMs, kDt);
  CHECK(c.kind == TeleopCommand::Kind::stop);
  CHECK(c.reason == "input lost: none for 0.26 s (input_timeout_s 0.25)");
  CHECK(controller.latched());
  s = at_rest(s.joints);
  CHECK(controller.step(s, 268 * kMs, kDt).kind == TeleopCommand::Kind::hold);  // reported once
  controller.set_input(held(twist(0.05, 0, 0), 270 * kMs));
  CHECK(controller.step(s, 270 * kMs, kDt).kind == TeleopCommand::Kind::velocity);
  CHECK_FALSE(controller.latched());
}

TEST_CASE("the limits are checked when the controller is made") {
  const auto refused = [](const std::function<void(TeleopLimits&)>& change, const std::string& field) {
    TeleopLimits limits;
    change(limits);
    CHECK_THROWS_WITH(TeleopController(limits, JointLimits::ur5()), Catch::Contains(field));
  };
  refused([](TeleopLimits& l) { l.max_linear_velocity = 0; }, "max_linear_velocity");
  refused([](TeleopLimits& l) { l.max_angular_velocity = -1; }, "max_angular_velocity");
  refused([](TeleopLimits& l) { l.damping = std::nan(""); }, "damping");
  refused([](TeleopLimits& l) { l.joint_velocity_fraction = 1.5; }, "joint_velocity_fraction");
  refused([](TeleopLimits& l) { l.joint_acceleration_fraction = 0; }, "joint_acceleration_fraction");
  refused([](TeleopLimits& l) { l.input_timeout_s = 0; }, "input_timeout_s");
  refused([](TeleopLimits& l) { l.workspace_min.z() = l.workspace_max.z(); }, "workspace_min must be below workspace_max");
  JointLimits joints = JointLimits::ur5();
  joints.max_acceleration[2] = 0;
  CHECK_THROWS_WITH(TeleopController(TeleopLimits{}, joints), Catch::Contains("joint 3 max_acceleration"));
  TeleopController ok(TeleopLimits{}, JointLimits::ur5());
  CHECK_THROWS_WITH(ok.step(at_rest(home()), 0, 0.0), Catch::Contains("period_s"));
  CHECK_THROWS_WITH(ok.set_input(held(twist(std::nan(""), 0, 0), 0)), Catch::Contains("non-finite"));
}

TEST_CASE("on the twin: a constant +x twist moves the flange about v * T; releasing the deadman stops it in one period") {
  Cell cell;
  const double v = 0.1;
  const Eigen::Vector3d start = ur5::forward(cell.sim.state().joints).translation();
  const int periods = 250;  // 2 s
  for (int k = 0; k < periods; ++k) {
    cell.teleop.set_input(held(twist(v, 0, 0), cell.now));
    REQUIRE(cell.period().kind == TeleopCommand::Kind::velocity);
    REQUIRE(cell.sim.state().failed == 0);
  }
  cell.sim.sync(cell.now);
  const Eigen::Vector3d moved = ur5::forward(cell.sim.state().joints).translation() - start;
  // The ramp from rest to the cruise velocity costs half its duration.
  const Joints cruise = cell.teleop.desired_velocity(twist(v, 0, 0), cell.sim.state(), kDt);
  const double ramp_s = cruise.cwiseAbs().maxCoeff() / cell.teleop.acceleration();
  const double expected = v * (periods * kDt - ramp_s / 2);
  CHECK(moved.x() == Approx(expected).margin(0.05 * v * periods * kDt));  // lambda = 0.05 tracks within a few %
  CHECK(std::abs(moved.y()) < 0.01);
  CHECK(std::abs(moved.z()) < 0.01);
  for (std::size_t k = 1; k < cell.samples.size(); ++k) {
    const Joints dv = cell.samples[k].velocities - cell.samples[k - 1].velocities;
    REQUIRE(dv.cwiseAbs().maxCoeff() <= cell.teleop.acceleration() * kDt + 1e-12);
    REQUIRE(cell.samples[k].velocities.cwiseAbs().maxCoeff() <= 1.05 + 1e-12);
  }

  cell.teleop.set_input({twist(v, 0, 0), false, cell.now});
  const TeleopCommand stop = cell.period();
  CHECK(stop.kind == TeleopCommand::Kind::stop);
  CHECK(stop.reason == "deadman released");
  const Joints at_stop = cell.sim.state().joints;
  cell.sim.sync(cell.now);  // the next control period
  CHECK(cell.samples.back().velocities.isZero());
  CHECK(cell.sim.state().joints == at_stop);
  CHECK_FALSE(cell.sim.state().moving);
  for (int k = 0; k < 10; ++k) CHECK(cell.period().kind == TeleopCommand::Kind::hold);  // latched
  CHECK(cell.sim.state().joints == at_stop);
}

TEST_CASE("on the twin: a zero twist ramps the arm down, then holds with no command stream") {
  Cell cell;
  for (int k = 0; k < 100; ++k) {
    cell.teleop.set_input(held(twist(0, 0.08, 0), cell.now));
    cell.period();
  }
  REQUIRE(cell.sim.state().moving);
  TeleopCommand c;
  int ramp = 0;
  do {
    cell.teleop.set_input(held(Twist::Zero(), cell.now));
    c = cell.period();
    ++ramp;
  } while (c.kind == TeleopCommand::Kind::velocity && ramp < 200);
  CHECK(c.kind == TeleopCommand::Kind::hold);
  CHECK(ramp > 5);  // decelerated over several periods, within the acceleration limit
  CHECK_FALSE(cell.sim.state().moving);
  CHECK(cell.sim.state().velocities.isZero());
  CHECK(cell.sim.state().failed == 0);
  const int commands = cell.commands;
  for (int k = 0; k < 50; ++k) {
    cell.teleop.set_input(held(Twist::Zero(), cell.now));
    CHECK(cell.period().kind == TeleopCommand::Kind::hold);
  }
  CHECK(cell.commands == commands);
  CHECK_FALSE(cell.teleop.active());
}
