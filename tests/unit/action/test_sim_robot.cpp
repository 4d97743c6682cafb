#include <catch2/catch.hpp>

#include <random>

#include "aura/action/sim_robot.hpp"

using namespace aura::action;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;

Joints home() { return SimConfig{}.initial_joints; }

// Records every sample the twin reports.
struct Recorder {
  std::vector<RobotState> samples;
  void attach(SimulatedUr5& sim) {
    sim.set_observer([this](const RobotState& s) { samples.push_back(s); });
  }
};

void check_limits(const std::vector<RobotState>& samples, double speed, const JointLimits& limits) {
  const double dt = 0.008;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (int i = 0; i < 6; ++i) {
      REQUIRE(std::abs(samples[k].velocities[i]) <= speed * limits.max_velocity[i] + 1e-9);
      if (k > 0) {
        const double accel = (samples[k].velocities[i] - samples[k - 1].velocities[i]) / dt;
        REQUIRE(std::abs(accel) <= speed * limits.max_acceleration[i] + 1e-6);
      }
    }
    REQUIRE(limits.contains(samples[k].joints));
  }
}

}  // namespace

TEST_CASE("trapezoidal profiles: triangular and with a cruise phase") {
  const Trapezoid t = Trapezoid::plan(1.0, 1.0, 1.0);  // reaches 1 m/s after 1 m? no: triangular
  CHECK(t.cruise_time == 0.0);
  CHECK(t.duration == Approx(2.0));
  CHECK(t.peak_velocity == Approx(1.0));
  const Trapezoid c = Trapezoid::plan(3.0, 1.0, 1.0);
  CHECK(c.cruise_time == Approx(2.0));
  CHECK(c.duration == Approx(4.0));
  CHECK(c.position(2.0) == Approx(1.5));
  CHECK(c.position(4.0) == 3.0);
  CHECK(c.velocity(0.5) == Approx(0.5));
  CHECK(c.velocity(3.5) == Approx(0.5));
}

TEST_CASE("the twin reports joint states at 125 Hz of simulated time") {
  SimulatedUr5 sim(SimConfig{}, 5 * kS);
  Recorder rec;
  rec.attach(sim);
  sim.sync(6 * kS);
  REQUIRE(rec.samples.size() == 125);
  CHECK(rec.samples.front().time_ns == 5 * kS + 8 * kMs);
  CHECK(rec.samples.back().time_ns == 6 * kS);
  sim.sync(6 * kS + 7 * kMs);  // less than one period: nothing happens
  CHECK(rec.samples.size() == 125);
}

TEST_CASE("a joint move is synchronized, honours velocity and acceleration limits and speed") {
  for (const double speed : {1.0, 0.5, 0.2}) {
    SimulatedUr5 sim(SimConfig{}, 0);
    Recorder rec;
    rec.attach(sim);
    Joints target = home();
    target[0] += 1.5;  // the limiting joint
    target[2] -= 0.5;
    const CommandId id = sim.move_joints(target, speed);
    sim.sync(20 * kS);
    CHECK(sim.state().completed >= id);
    CHECK(sim.state().failed == 0);
    CHECK((sim.state().joints - target).norm() < 1e-12);
    check_limits(rec.samples, speed, JointLimits::ur5());
    // Time to finish: D / v + v / a for the limiting joint.
    const double v = 1.05 * speed, a = 1.4 * speed;
    const double expected = 1.5 / v + v / a;
    std::size_t arrival = 0;
    for (std::size_t k = 0; k < rec.samples.size(); ++k)
      if (rec.samples[k].moving) arrival = k + 1;
    CHECK(static_cast<double>(arrival + 1) * 0.008 == Approx(expected).margin(0.0081));
    // Synchronized: joint 2 is a third of the way when joint 0 is.
    for (const RobotState& s : rec.samples)
      REQUIRE((s.joints[2] - home()[2]) == Approx(-(s.joints[0] - home()[0]) / 3.0).margin(1e-9));
  }
}

TEST_CASE("the twin refuses joint targets outside the limits") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Joints bad = home();
  bad[1] = 7.0;
  const CommandId id = sim.move_joints(bad, 1.0);
  CHECK(sim.state().failed == id);
  CHECK_THAT(sim.state().fault, Catch::Contains("joint limits"));
  CHECK_FALSE(sim.state().moving);
}

TEST_CASE("a linear move keeps the flange on the straight line within the limits") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Recorder rec;
  rec.attach(sim);
  const Eigen::Isometry3d start = ur5::forward(home());
  Pose goal = to_pose(start);
  goal.position += Eigen::Vector3d(0.1, -0.15, -0.1);
  const CommandId id = sim.move_linear(goal, 1.0);
  REQUIRE(sim.state().failed == 0);
  sim.sync(10 * kS);
  CHECK(sim.state().completed >= id);
  const Eigen::Isometry3d end = ur5::forward(sim.state().joints);
  CHECK((end.translation() - goal.position).norm() < 1e-6);
  const Eigen::Vector3d line = (goal.position - start.translation()).normalized();
  double previous = 0.0;
  for (const RobotState& s : rec.samples) {
    const Eigen::Vector3d p = ur5::forward(s.joints).translation() - start.translation();
    REQUIRE((p - p.dot(line) * line).norm() < 1e-4);  // on the line
    const double along = p.dot(line);
    REQUIRE(along >= previous - 1e-9);                // monotone
    REQUIRE((along - previous) / 0.008 <= 0.25 + 1e-6);  // linear speed limit
    previous = along;
    for (int i = 0; i < 6; ++i) REQUIRE(std::abs(s.velocities[i]) <= 1.05 + 1e-9);
  }
}

TEST_CASE("a linear move out of the workspace fails before it starts") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Pose far = to_pose(ur5::forward(home()));
  far.position.x() += 1.5;
  const CommandId id = sim.move_linear(far, 1.0);
  CHECK(sim.state().failed == id);
  CHECK_THAT(sim.state().fault, Catch::Contains("movel path"));
  CHECK_FALSE(sim.state().moving);
}

TEST_CASE("the gripper takes its stroke time to close") {
  SimulatedUr5 sim(SimConfig{}, 0);
  const CommandId id = sim.set_gripper(1.0);
  sim.sync(600 * kMs);
  CHECK(sim.state().gripper_moving);
  CHECK(sim.state().completed < id);
  CHECK(sim.state().gripper == Approx(600.0 / 700.0).margin(0.02));
  sim.sync(704 * kMs);
  CHECK_FALSE(sim.state().gripper_moving);
  CHECK(sim.state().gripper == 1.0);
  CHECK(sim.state().completed >= id);
}

TEST_CASE("pause decelerates within the limits and holds; resume finishes the move") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Recorder rec;
  rec.attach(sim);
  Joints target = home();
  target[0] += 2.0;
  const CommandId id = sim.move_joints(target, 1.0);
  sim.sync(1 * kS);  // cruising
  sim.pause();
  sim.sync(3 * kS);
  CHECK(sim.state().paused);
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().completed < id);
  const Joints held = sim.state().joints;
  sim.sync(4 * kS);
  CHECK(sim.state().joints == held);
  sim.resume();
  sim.sync(10 * kS);
  CHECK(sim.state().completed >= id);
  CHECK((sim.state().joints - target).norm() < 1e-12);
  check_limits(rec.samples, 1.0, JointLimits::ur5());
}

TEST_CASE("stop halts the arm within one control period") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Joints target = home();
  target[0] += 2.0;
  const CommandId id = sim.move_joints(target, 1.0);
  sim.sync(1 * kS);
  REQUIRE(sim.state().velocities.norm() > 0.5);
  sim.stop();
  CHECK(sim.state().failed == id);
  CHECK(sim.state().fault == "stopped");
  const Joints at_stop = sim.state().joints;
  sim.sync(1 * kS + 8 * kMs);
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().joints == at_stop);
}

TEST_CASE("the twin is deterministic whatever the sync pattern") {
  auto run = [](const std::vector<std::int64_t>& syncs) {
    SimulatedUr5 sim(SimConfig{}, 0);
    Pose goal = to_pose(ur5::forward(home()));
    goal.position.z() -= 0.2;
    sim.move_linear(goal, 0.7);
    for (std::int64_t t : syncs) sim.sync(t);
    return sim.state();
  };
  std::mt19937_64 rng(3);
  std::vector<std::int64_t> ragged;
  for (std::int64_t t = 0; t < 3 * kS; t += static_cast<std::int64_t>(rng() % (50 * kMs))) ragged.push_back(t);
  ragged.push_back(3 * kS);
  const RobotState a = run({3 * kS}), b = run(ragged);
  CHECK(a.time_ns == b.time_ns);
  CHECK(a.joints == b.joints);  // bit for bit
}

TEST_CASE("velocity mode ramps at the acceleration, holds the velocity and integrates in whole periods") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Recorder rec;
  rec.attach(sim);
  Joints v = Joints::Zero();
  v[0] = 0.5;
  v[2] = -0.25;
  const CommandId id = sim.speed_joints(v, 1.0);
  CHECK(sim.state().moving);
  sim.sync(1 * kS);
  REQUIRE(rec.samples.size() == 125);
  // Joint 0 ramps 0.008 rad/s per period to 0.5 (63 periods), joint 2 reaches -0.25 sooner.
  CHECK(rec.samples[0].velocities[0] == Approx(0.008));
  CHECK(rec.samples[0].velocities[2] == Approx(-0.008));
  CHECK(rec.samples[40].velocities[0] == Approx(0.328));
  CHECK(rec.samples[40].velocities[2] == -0.25);
  CHECK(rec.samples.back().velocities == v);
  for (std::size_t k = 1; k < rec.samples.size(); ++k) {
    const Joints dq = rec.samples[k].joints - rec.samples[k - 1].joints;
    REQUIRE((dq - rec.samples[k].velocities * 0.008).cwiseAbs().maxCoeff() < 1e-12);  // q += v dt
    REQUIRE((rec.samples[k].velocities - rec.samples[k - 1].velocities).cwiseAbs().maxCoeff() <= 0.008 + 1e-12);
  }
  CHECK(sim.state().completed < id);  // it holds until replaced
  CHECK(sim.state().failed == 0);
}

TEST_CASE("a new speed_joints replaces the running one; zero decelerates to rest and completes") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Joints v = Joints::Zero();
  v[1] = 0.4;
  const CommandId first = sim.speed_joints(v, 1.4);
  sim.sync(1 * kS);
  const CommandId second = sim.speed_joints(-v, 1.4);  // reverses without failing
  CHECK(sim.state().completed >= first);
  CHECK(sim.state().failed == 0);
  CHECK(sim.state().completed < second);
  sim.sync(2 * kS);
  CHECK(sim.state().velocities == -v);
  const CommandId halt = sim.speed_joints(Joints::Zero(), 1.4);
  CHECK(sim.state().completed >= second);
  sim.sync(2 * kS + 200 * kMs);  // 0.4 / 1.4 = 0.29 s to rest
  CHECK(sim.state().moving);
  CHECK(sim.state().completed < halt);
  sim.sync(2 * kS + 320 * kMs);
  CHECK_FALSE(sim.state().moving);
  CHECK(sim.state().completed >= halt);
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().failed == 0);
}

TEST_CASE("velocity mode stops the arm at a joint limit and is exclusive with move_*") {
  SimConfig config;
  config.limits.upper[3] = config.initial_joints[3] + 0.05;
  SimulatedUr5 sim(config, 0);
  Joints v = Joints::Zero();
  v[3] = 0.5;
  const CommandId id = sim.speed_joints(v, 1.4);
  const CommandId move = sim.move_joints(home(), 1.0);
  CHECK(sim.state().failed == move);
  CHECK_THAT(sim.state().fault, Catch::Contains("already running"));
  sim.sync(2 * kS);
  CHECK(sim.state().failed == id);
  CHECK_THAT(sim.state().fault, Catch::Contains("joint 4 would cross its upper limit"));
  CHECK_FALSE(sim.state().moving);
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().joints[3] <= config.limits.upper[3]);
  CHECK(sim.state().joints[3] > config.limits.upper[3] - 0.5 * 0.008);

  Joints target = home();
  target[0] += 0.5;
  sim.move_joints(target, 1.0);
  const CommandId refused = sim.speed_joints(v, 1.0);
  CHECK(sim.state().failed == refused);
  CHECK_THAT(sim.state().fault, Catch::Contains("move_* motion is running"));
  Joints fast = Joints::Zero();
  fast[0] = 2.0;
  sim.stop();
  const CommandId too_fast = sim.speed_joints(fast, 1.0);
  CHECK(sim.state().failed == too_fast);
  CHECK_THAT(sim.state().fault, Catch::Contains("joint 1 velocity"));
  const CommandId bad_acceleration = sim.speed_joints(v, 5.0);
  CHECK(sim.state().failed == bad_acceleration);
}

TEST_CASE("velocity mode: stop within one period, pause brakes and holds, the speed fraction scales it") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Joints v = Joints::Zero();
  v[0] = 0.5;
  const CommandId id = sim.speed_joints(v, 1.4);
  sim.sync(1 * kS);
  sim.pause();
  sim.sync(2 * kS);
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().moving);  // held, not finished
  CHECK(sim.state().completed < id);
  sim.resume();
  sim.set_speed_fraction(0.5);
  sim.sync(3 * kS);
  CHECK(sim.state().velocities[0] == Approx(0.25));  // f * v
  const Joints at_stop = sim.state().joints;
  sim.stop();
  CHECK(sim.state().failed == id);
  CHECK(sim.state().fault == "stopped");
  sim.sync(3 * kS + 8 * kMs);
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().joints == at_stop);
}
