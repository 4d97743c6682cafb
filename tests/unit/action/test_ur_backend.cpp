// UrBackend against the local fake controller (real sockets, real RTDE framing).
#include <catch2/catch.hpp>

#include <chrono>
#include <functional>
#include <thread>

#include "aura/action/ur_backend.hpp"
#include "fake_ur_controller.hpp"

using namespace aura::action;
using aura::test::FakeUrController;
using aura::test::FakeUrOptions;

namespace {

std::int64_t host_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Syncs the backend with host time until `done` holds (or 5 s pass).
bool sync_until(UrBackend& robot, const std::function<bool()>& done, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    robot.sync(host_now());
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

bool has_event(std::vector<BackendEvent>& seen, UrBackend& robot, const std::string& type) {
  for (auto& e : robot.take_events()) seen.push_back(e);
  for (const auto& e : seen)
    if (e.type == type) return true;
  return false;
}

const Joints kTarget = (Joints() << 0.3, -1.4, 1.4, -1.5, -1.5708, 0.2).finished();

}  // namespace

TEST_CASE("the backend connects, streams state and runs a movej to completion") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  CHECK_FALSE(robot.state().available);
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  CHECK((robot.state().joints - fake.joints()).norm() < 0.01);
  CHECK(robot.control_period_ns() == 2'000'000);

  const CommandId id = robot.move_joints(kTarget, 0.5);
  CHECK(robot.state().moving);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= id; }));
  CHECK(robot.state().failed == 0);
  CHECK_FALSE(robot.state().moving);
  CHECK((robot.state().joints - kTarget).cwiseAbs().maxCoeff() <= robot.config().joint_tolerance);
  CHECK(robot.state().velocities.cwiseAbs().maxCoeff() < robot.config().still_velocity);
  const auto scripts = fake.scripts();
  REQUIRE(scripts.size() == 1);
  CHECK_THAT(scripts[0], Catch::Contains("movej([0.3, -1.4, 1.4, -1.5, -1.5708, 0.2], a=0.7, v=0.525)"));
}

TEST_CASE("a movel completes when the TCP is at the target pose") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  Pose target = to_pose(ur5::forward(kTarget));
  const CommandId id = robot.move_linear(target, 1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= id; }));
  CHECK(robot.state().failed == 0);
  CHECK((to_pose(ur5::forward(fake.joints())).position - target.position).norm() < 1e-3);
  CHECK_THAT(fake.scripts().back(), Catch::Contains("movel(p["));
}

TEST_CASE("stop halts the arm mid-motion and fails the motion as stopped") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const CommandId id = robot.move_joints(kTarget, 0.2);
  REQUIRE(sync_until(robot, [&] { return robot.state().velocities.cwiseAbs().maxCoeff() > 0.01; }));
  robot.stop();
  CHECK(robot.state().failed == id);
  CHECK(robot.state().fault == "stopped");
  REQUIRE(sync_until(robot, [&] { return !fake.moving(); }));
  const Joints halted = fake.joints();
  CHECK((halted - kTarget).cwiseAbs().maxCoeff() > 0.01);  // stopped short of the target
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  CHECK((fake.joints() - halted).norm() == 0.0);
  CHECK_THAT(fake.scripts().back(), Catch::Contains("stopj("));
  REQUIRE(sync_until(robot, [&] { return !fake.dashboard_commands().empty(); }));
  CHECK(fake.dashboard_commands().back() == "stop");
}

TEST_CASE("pause holds the motion and resume finishes it") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const CommandId id = robot.move_joints(kTarget, 0.2);
  REQUIRE(sync_until(robot, [&] { return fake.moving(); }));
  robot.pause();
  REQUIRE(sync_until(robot, [&] { return !fake.moving(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  robot.sync(host_now());
  CHECK(robot.state().completed < id);  // held, not finished
  CHECK(robot.state().paused);
  robot.resume();
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= id; }));
  CHECK(robot.state().failed == 0);
  CHECK((fake.joints() - kTarget).cwiseAbs().maxCoeff() <= robot.config().joint_tolerance);
}

TEST_CASE("a protective stop fails the motion, raises a safety event and is cleared only on request") {
  FakeUrOptions options;
  options.unlock_delay_s = 0.0;
  FakeUrController fake(options);
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const CommandId id = robot.move_joints(kTarget, 0.2);
  REQUIRE(sync_until(robot, [&] { return fake.moving(); }));
  fake.protective_stop();
  REQUIRE(sync_until(robot, [&] { return robot.state().failed == id; }));
  CHECK_THAT(robot.state().fault, Catch::Contains("PROTECTIVE_STOP"));
  std::vector<BackendEvent> seen;
  CHECK(has_event(seen, robot, "safety"));
  // Nothing clears it by itself; new motions are refused meanwhile.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  robot.sync(host_now());
  CHECK(fake.safety_mode() == 3);
  const CommandId refused = robot.move_joints(kTarget, 0.2);
  CHECK(robot.state().failed == refused);
  CHECK_THAT(robot.state().fault, Catch::Contains("safety mode PROTECTIVE_STOP"));
  for (const auto& c : fake.dashboard_commands()) CHECK(c != "unlock protective stop");
  // The operator's request through the dashboard.
  CHECK(robot.unlock_protective_stop() == "Protective stop releasing");
  REQUIRE(sync_until(robot, [&] { return robot.last_sample().safety_mode == 1; }));
  const CommandId again = robot.move_joints(kTarget, 1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= again; }));
  CHECK(robot.state().failed == refused);  // the last failure is still the refused one
}

TEST_CASE("clear_protective_stop: refused within the controller's wait, done after it, and the arm moves again") {
  FakeUrOptions options;
  options.unlock_delay_s = 0.3;
  FakeUrController fake(options);
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const CommandId id = robot.move_joints(kTarget, 0.2);
  REQUIRE(sync_until(robot, [&] { return fake.moving(); }));
  fake.protective_stop();  // mid-motion
  REQUIRE(sync_until(robot, [&] { return robot.state().failed == id; }));
  try {
    robot.clear_protective_stop(1.0);
    FAIL("the unlock within the controller's wait was accepted");
  } catch (const UrRecoveryRefused& e) {
    CHECK(e.retry_later());
    CHECK_THAT(e.what(), Catch::StartsWith("the controller refused to unlock the protective stop: Cannot unlock "
                                           "protective stop until 5s after occurrence"));
    REQUIRE(e.done().size() == 2);
    CHECK(e.done()[0] == "close safety popup: closing safety popup");
  }
  CHECK(fake.safety_mode() == 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  const UrRecovery done = robot.clear_protective_stop(1.0);
  CHECK(done.cleared);
  CHECK(done.done == std::vector<std::string>{"close safety popup: closing safety popup",
                                              "unlock protective stop: Protective stop releasing"});
  CHECK(done.safety_mode == "NORMAL");
  CHECK(done.robot_mode == "RUNNING");
  std::vector<BackendEvent> seen;
  REQUIRE(sync_until(robot, [&] { return has_event(seen, robot, "safety_cleared"); }));
  const CommandId again = robot.move_joints(kTarget, 1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= again; }));
  CHECK(robot.state().failed == id);  // the motion after the recovery succeeded
  CHECK((fake.joints() - kTarget).cwiseAbs().maxCoeff() <= robot.config().joint_tolerance);
  // With nothing to clear it says so and sends nothing.
  const auto commands = fake.dashboard_commands().size();
  const UrRecovery nothing = robot.clear_protective_stop(1.0);
  CHECK_FALSE(nothing.cleared);
  CHECK(nothing.done.empty());
  CHECK(fake.dashboard_commands().size() == commands);
}

TEST_CASE("clear_protective_stop: an emergency stop is refused; once released the arm is powered on again") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  fake.emergency_stop();
  REQUIRE(sync_until(robot, [&] { return robot.last_sample().safety_mode == 7; }));
  try {
    robot.clear_protective_stop(1.0);
    FAIL("an emergency stop was cleared remotely");
  } catch (const UrRecoveryRefused& e) {
    CHECK_FALSE(e.retry_later());
    CHECK_THAT(e.what(), Catch::Contains("ROBOT_EMERGENCY_STOP: an emergency stop cannot be cleared remotely"));
    CHECK(e.done().empty());
  }
  CHECK(fake.dashboard_commands().empty());
  fake.release_emergency_stop();
  REQUIRE(sync_until(robot, [&] { return robot.last_sample().safety_mode == 1; }));
  CHECK(fake.robot_mode() == 3);  // still powered off
  const UrRecovery done = robot.clear_protective_stop(1.0);
  CHECK(done.cleared);
  CHECK(done.done == std::vector<std::string>{"power on: Powering on", "brake release: Brake releasing"});
  CHECK(done.robot_mode == "RUNNING");
  const CommandId id = robot.move_joints(kTarget, 1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= id; }));
  CHECK(robot.state().failed == 0);
}

TEST_CASE("a dropped connection fails the run, makes the robot unavailable, and it reconnects") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const CommandId id = robot.move_joints(kTarget, 0.1);
  REQUIRE(sync_until(robot, [&] { return fake.moving(); }));
  fake.drop_connections(/*refuse=*/true);
  REQUIRE(sync_until(robot, [&] { return !robot.state().available; }));
  CHECK(robot.state().failed == id);
  CHECK_THAT(robot.state().fault, Catch::Contains("connection to the controller lost"));
  std::vector<BackendEvent> seen;
  CHECK(has_event(seen, robot, "connection_lost"));
  // While it is down, every command fails at once.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  robot.sync(host_now());
  const CommandId refused = robot.set_gripper(1.0);
  CHECK(robot.state().failed == refused);
  CHECK_THAT(robot.state().fault, Catch::Contains("robot unavailable"));
  fake.accept_connections();
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  CHECK(has_event(seen, robot, "connected"));
  const CommandId after = robot.move_joints(kTarget, 1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= after; }));
  CHECK(robot.state().failed == refused);
}

TEST_CASE("gripper(1) closes the Robotiq gripper to 255 and gripper(0) opens it to 0") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));  // includes activation
  CHECK(fake.gripper_commands().front() == "SET ACT 1");
  const CommandId close = robot.set_gripper(1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= close; }));
  CHECK(robot.state().failed == 0);
  CHECK(fake.gripper_position() == 255);  // closed on the device
  CHECK(robot.state().gripper == 1.0);    // and reported closed
  bool sent = false;
  for (const auto& c : fake.gripper_commands()) sent |= c == "SET POS 255 SPE 255 FOR 100 GTO 1";
  CHECK(sent);
  const CommandId open = robot.set_gripper(0.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= open; }));
  CHECK(fake.gripper_position() == 0);
  CHECK(robot.state().gripper == 0.0);
  const CommandId half = robot.set_gripper(0.25);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= half; }));
  CHECK(fake.gripper_position() == 64);
}

TEST_CASE("compliant(on) sends force mode, compliant(off) ends it") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  robot.set_compliant(true);
  CHECK(robot.state().compliant);
  REQUIRE(sync_until(robot, [&] { return fake.force_mode(); }));
  robot.set_compliant(false);
  REQUIRE(sync_until(robot, [&] { return !fake.force_mode(); }));
  CHECK(fake.scripts().back() == "def aura_force_2():\n  end_force_mode()\nend\n");
  // stop() ends force mode as well: its stopj program replaces the force-mode program.
  robot.set_compliant(true);
  REQUIRE(sync_until(robot, [&] { return fake.force_mode(); }));
  robot.stop();
  CHECK_FALSE(robot.state().compliant);
  REQUIRE(sync_until(robot, [&] { return !fake.force_mode(); }));
  CHECK_THAT(fake.scripts().back(), Catch::Contains("stopj("));
}

TEST_CASE("a powered-off arm refuses motions until the operator powers it on and releases the brakes") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  fake.power_off();
  REQUIRE(sync_until(robot, [&] { return robot.last_sample().robot_mode == 3; }));
  const CommandId refused = robot.move_joints(kTarget, 1.0);
  CHECK(robot.state().failed == refused);
  CHECK_THAT(robot.state().fault, Catch::Contains("robot mode POWER_OFF"));
  CHECK(fake.scripts().empty());
  CHECK(robot.power_on() == "Powering on");
  CHECK(robot.brake_release() == "Brake releasing");
  CHECK(robot.dashboard("robotmode") == "Robotmode: RUNNING");
  REQUIRE(sync_until(robot, [&] { return robot.last_sample().robot_mode == 7; }));
  const CommandId id = robot.move_joints(kTarget, 1.0);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= id; }));
  CHECK(robot.state().failed == refused);
}

TEST_CASE("a malformed RTDE stream is a lost connection with the decoder's reason, then a reconnect") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  fake.send_malformed_rtde();
  REQUIRE(sync_until(robot, [&] { return !robot.state().available; }));
  std::vector<BackendEvent> seen;
  CHECK(has_event(seen, robot, "connection_lost"));
  bool named = false;
  for (const auto& e : seen) named |= e.message.find("package size of 1, expected at least 3") != std::string::npos;
  CHECK(named);
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));  // the fake accepts again
}

TEST_CASE("speed_joints sends a watched speedj; the controller holds it speedj_hold_s, then stops the arm") {
  FakeUrController fake;
  UrConfig config = fake.backend_config();
  config.speedj_hold_s = 0.3;
  UrBackend robot(config, host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const Joints start = fake.joints();
  Joints v = Joints::Zero();
  v[0] = 0.3;
  const CommandId id = robot.speed_joints(v, 1.4);
  CHECK(robot.state().moving);
  REQUIRE(sync_until(robot, [&] { return robot.state().failed == id; }));
  CHECK_THAT(robot.state().fault, Catch::Contains("speedj hold of 0.3 s ran out"));
  CHECK_FALSE(robot.state().moving);
  const std::string script = fake.scripts().back();
  CHECK_THAT(script, Catch::Contains("speedj([0.3, 0.0, 0.0, 0.0, 0.0, 0.0], a=1.4, t=0.3)"));
  CHECK_THAT(script, Catch::Contains("stopj(1.4)"));
  CHECK_THAT(script, Catch::Contains("read_input_integer_register(24)"));  // the heartbeat watch
  // Ramped to 0.3 rad/s at 1.4 rad/s^2 (0.21 s) and held it until 0.3 s: 0.058 rad.
  const Joints halted = fake.joints();
  CHECK(halted[0] - start[0] == Approx(0.3 * 0.3 - 0.3 * 0.3 / (2 * 1.4)).margin(0.004));
  CHECK((halted.tail<5>() - start.tail<5>()).norm() == 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  CHECK_FALSE(fake.moving());
  CHECK(fake.joints() == halted);
}

TEST_CASE("a stream of speed_joints replaces one another; a zero velocity stops the arm and completes") {
  FakeUrController fake;
  UrConfig config = fake.backend_config();
  config.speedj_hold_s = 0.3;  // lenient: a loaded test machine may pause the stream
  UrBackend robot(config, host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  const Joints start = fake.joints();
  Joints v = Joints::Zero();
  v[1] = -0.2;
  CommandId last = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(400);
  while (std::chrono::steady_clock::now() < end) {
    const CommandId id = robot.speed_joints(v, 1.4);
    REQUIRE(robot.state().completed >= last);  // the one it replaced
    last = id;
    sync_until(robot, [] { return false; }, 0.01);
    REQUIRE(robot.state().failed == 0);
  }
  CHECK(robot.state().moving);
  CHECK(robot.state().velocities[1] < -0.1);
  const CommandId refused = robot.move_joints(kTarget, 0.5);
  CHECK(robot.state().failed == refused);
  CHECK_THAT(robot.state().fault, Catch::Contains("already running"));
  const CommandId halt = robot.speed_joints(Joints::Zero(), 1.4);
  CHECK(robot.state().completed >= last);
  REQUIRE(sync_until(robot, [&] { return robot.state().completed >= halt; }));
  CHECK(robot.state().failed == refused);  // nothing failed since
  CHECK_FALSE(robot.state().moving);
  CHECK(robot.state().velocities.cwiseAbs().maxCoeff() < robot.config().still_velocity);
  CHECK_THAT(fake.scripts().back(), Catch::Contains("stopj(1.4)"));
  CHECK(fake.joints()[1] - start[1] < -0.03);
  CHECK_FALSE(fake.moving());

  // Exclusive with move_*, and refused beyond the limits.
  robot.move_joints(kTarget, 1.0);
  const CommandId during = robot.speed_joints(v, 1.4);
  CHECK(robot.state().failed == during);
  CHECK_THAT(robot.state().fault, Catch::Contains("move_* motion is running"));
  REQUIRE(sync_until(robot, [&] { return !robot.state().moving; }));
  Joints fast = Joints::Zero();
  fast[2] = 2.0;
  const CommandId too_fast = robot.speed_joints(fast, 1.4);
  CHECK(robot.state().failed == too_fast);
  CHECK_THAT(robot.state().fault, Catch::Contains("joint 3 velocity 2.0 rad/s exceeds the limit 1.05"));
  const CommandId too_sharp = robot.speed_joints(v, 3.0);
  CHECK(robot.state().failed == too_sharp);
  CHECK_THAT(robot.state().fault, Catch::Contains("acceleration outside (0, 1.4]"));
}

TEST_CASE("stop ends a velocity command at once") {
  FakeUrController fake;
  UrBackend robot(fake.backend_config(), host_now());
  REQUIRE(sync_until(robot, [&] { return robot.state().available; }));
  Joints v = Joints::Zero();
  v[0] = 0.2;
  const CommandId id = robot.speed_joints(v, 1.4);
  REQUIRE(sync_until(robot, [&] { return fake.moving(); }));
  robot.stop();
  CHECK(robot.state().failed == id);
  CHECK(robot.state().fault == "stopped");
  REQUIRE(sync_until(robot, [&] { return !fake.moving(); }));
  CHECK_THAT(fake.scripts().back(), Catch::Contains("stopj("));
}
