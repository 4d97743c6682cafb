// Motion bounds and timeouts (aura/action/motion_bounds.hpp) on the simulated UR5: checked
// conversions, limits out of range refused by the backends, a motion that cannot finish in
// its planned time stopped with a reason, paused time not counted, and a motion whose
// timeout would exceed kMaxMotionSeconds refused before the arm moves.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "aura/action/interpreter.hpp"
#include "aura/action/motion_bounds.hpp"
#include "aura/action/sim_robot.hpp"
#include "aura/action/ur_backend.hpp"

using namespace aura::action;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;
const Joints kFar = (Joints() << 1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0).finished();

Program compile(const std::string& text) {
  static const NamedPositions none;
  ParseOptions o;
  o.positions = &none;
  ParseResult r = parse_program(text, "inline.prog", o);
  for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
  REQUIRE(r.ok());
  return std::move(*r.program);
}

void run_to_end(Interpreter& in, std::int64_t& now, std::int64_t limit = 600 * kS) {
  while (!is_terminal(in.state()) && now < limit) in.advance_to(now += 100 * kMs);
}

}  // namespace

TEST_CASE("seconds to nanoseconds is checked: NaN, negative and too long are refused") {
  CHECK(checked_ns(1.5, 10.0) == 1'500'000'000);
  CHECK(checked_ns(0.0, 10.0) == 0);
  CHECK_FALSE(checked_ns(-1e-9, 10.0));
  CHECK_FALSE(checked_ns(std::nan(""), 10.0));
  CHECK_FALSE(checked_ns(std::numeric_limits<double>::infinity(), 1e300));
  CHECK_FALSE(checked_ns(1e10, kMaxWaitSeconds));  // wait(1e10) overflowed int64 nanoseconds
  CHECK_FALSE(checked_ns(1e10, 1e12));             // a bound beyond the int64 range is refused too
}

TEST_CASE("accelerations and velocities outside their bounds are refused by both backends") {
  JointLimits limits = JointLimits::ur5();
  CHECK(motion_limits_problem(limits, 0.25, 1.2).empty());
  limits.max_acceleration[2] = 1e-300;
  CHECK(motion_limits_problem(limits, 0.25, 1.2) ==
        "joint 3 max_acceleration: found 1e-300, expected [0.01, 40] rad/s^2");
  CHECK_THAT(motion_limits_problem(JointLimits::ur5(), 0.25, std::nan("")), Catch::Contains("linear_acceleration: found NaN"));
  CHECK_THAT(motion_limits_problem(JointLimits::ur5(), 5.0, 1.2), Catch::Contains("linear_velocity: found 5"));

  SimConfig sim;
  sim.limits.max_acceleration.setConstant(1e-300);
  CHECK_THROWS_WITH(SimulatedUr5(sim, 0), Catch::Contains("sim: joint 1 max_acceleration: found 1e-300"));
  sim = SimConfig{};
  sim.linear_acceleration = 1e9;
  CHECK_THROWS_WITH(SimulatedUr5(sim, 0), Catch::Contains("linear_acceleration: found 1e+09, expected [0.01, 10]"));

  UrConfig ur;
  ur.host = "127.0.0.1";
  ur.limits.joint_acceleration = 1e-300;
  CHECK_THROWS_WITH(UrBackend(ur, 0), Catch::Contains("ur: joint 1 max_acceleration: found 1e-300"));
  ur = UrConfig{};
  ur.host = "127.0.0.1";
  ur.stop_deceleration = 0.0;
  CHECK_THROWS_WITH(UrBackend(ur, 0), Catch::Contains("ur: stop_deceleration: found 0, expected [0.1, 40] rad/s^2"));
}

TEST_CASE("the planned duration is the twin's: a movej at the default timeout finishes, well inside it") {
  SimulatedUr5 sim(SimConfig{}, 0);
  const double planned = planned_joint_move_s(sim.state().joints, kFar, 1.0, JointLimits::ur5());
  CHECK(planned == Approx(2.178).margin(0.01));  // 1.5 rad at 1.05 rad/s and 1.4 rad/s^2
  Interpreter in(compile("movetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])\n"), sim, NamedPositions{});
  std::int64_t now = 0;
  run_to_end(in, now);
  CHECK(in.state() == RunState::succeeded);
  CHECK(static_cast<double>(now) * 1e-9 == Approx(planned).margin(0.2));
}

TEST_CASE("a motion that does not finish in time stops the arm and fails the run with the reason") {
  // The interpreter plans with limits three times faster than the arm really has (a
  // misconfigured executor, a stalled joint): the arm cannot arrive in planned x 1 + 0.2 s.
  SimulatedUr5 sim(SimConfig{}, 0);
  InterpreterOptions o;
  o.limits.max_velocity.setConstant(3.15);
  o.limits.max_acceleration.setConstant(4.2);
  o.motion_timeout.factor = 1.0;
  o.motion_timeout.margin_s = 0.2;
  Interpreter in(compile("movetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])\nwait(1)\n"), sim, NamedPositions{}, o);
  std::int64_t now = 0;
  run_to_end(in, now);
  REQUIRE(in.state() == RunState::failed);
  CHECK_THAT(in.message(), Catch::Contains("inline.prog:1: movetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]): "
                                           "the motion did not finish within its timeout of"));
  CHECK_THAT(in.message(), Catch::Contains("x 1 + 0.2 s); the arm was stopped"));
  const double timeout = planned_joint_move_s(SimConfig{}.initial_joints, kFar, 1.0, o.limits) + 0.2;
  CHECK(static_cast<double>(now) * 1e-9 == Approx(timeout).margin(0.15));
  sim.sync(now + 100 * kMs);
  CHECK_FALSE(sim.state().moving);                              // stopped
  CHECK(std::abs(sim.state().joints[0] - 1.5) > 0.1);           // short of the target
  CHECK(in.events().back().result.rfind("failed: the motion did not finish", 0) == 0);
}

TEST_CASE("time spent paused does not count against a motion's timeout") {
  SimulatedUr5 sim(SimConfig{}, 0);
  InterpreterOptions o;
  o.motion_timeout.factor = 1.0;
  o.motion_timeout.margin_s = 1.0;
  Interpreter in(compile("movetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])\n"), sim, NamedPositions{}, o);
  std::int64_t now = 0;
  in.advance_to(now += 500 * kMs);
  in.pause();
  in.advance_to(now += 30 * kS);  // far longer than the timeout
  CHECK(in.state() == RunState::paused);
  in.resume();
  run_to_end(in, now);
  CHECK(in.state() == RunState::succeeded);
}

TEST_CASE("a gripper that never closes in time fails the run") {
  SimConfig slow;
  slow.gripper_stroke_time_s = 5.0;  // the arm's real gripper
  SimulatedUr5 sim(slow, 0);
  InterpreterOptions o;
  o.motion_timeout.gripper_stroke_time_s = 0.5;  // what the interpreter was told
  o.motion_timeout.factor = 1.0;
  o.motion_timeout.margin_s = 0.5;
  Interpreter in(compile("closegripper\n"), sim, NamedPositions{}, o);
  std::int64_t now = 0;
  run_to_end(in, now);
  REQUIRE(in.state() == RunState::failed);
  CHECK_THAT(in.message(), Catch::Contains("closegripper: the motion did not finish within its timeout of 1.00 s"));
}

TEST_CASE("a motion whose timeout would exceed the bound is refused before the arm moves") {
  SimulatedUr5 sim(SimConfig{}, 0);
  InterpreterOptions o;
  o.speed_scale = 1e-4;  // with set_speed(0.01): 1e-6 of the limits
  Interpreter in(compile("set_speed(0.01)\nmovetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])\n"), sim,
                 NamedPositions{}, o);
  std::int64_t now = 0;
  in.advance_to(now += 100 * kMs);
  REQUIRE(in.state() == RunState::failed);
  CHECK_THAT(in.message(), Catch::Contains("expected a timeout of at most 3600 s"));
  CHECK_FALSE(sim.state().moving);
  CHECK((sim.state().joints - SimConfig{}.initial_joints).norm() < 1e-12);
}
