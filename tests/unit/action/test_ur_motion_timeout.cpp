// A motion timeout on the UR backend: the local fake controller runs the movej program but
// its arm never arrives; the interpreter's timeout stops the arm (stopj) and fails the run.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "aura/action/interpreter.hpp"
#include "aura/action/ur_backend.hpp"
#include "fake_ur_controller.hpp"

using namespace aura::action;
using aura::test::FakeUrController;
using aura::test::FakeUrOptions;

namespace {

std::int64_t host_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

TEST_CASE("ur: a motion the controller never reports as arrived times out, the arm is stopped") {
  FakeUrOptions fake_options;
  fake_options.never_arrive = true;
  FakeUrController fake(fake_options);
  UrBackend robot(fake.backend_config(), host_now());
  const auto connect_until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!robot.state().available && std::chrono::steady_clock::now() < connect_until) {
    robot.sync(host_now());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(robot.state().available);

  ParseOptions parse;
  const NamedPositions none;
  parse.positions = &none;
  ParseResult program = parse_program("movej([0.3, -1.4, 1.4, -1.5, -1.5708, 0.2])\n", "stall.prog", parse);
  REQUIRE(program.ok());
  InterpreterOptions o;
  o.motion_timeout.factor = 1.0;
  o.motion_timeout.margin_s = 0.5;
  Interpreter in(std::move(*program.program), robot, none, o);
  const auto started = std::chrono::steady_clock::now();
  const auto until = started + std::chrono::seconds(30);
  while (!is_terminal(in.state()) && std::chrono::steady_clock::now() < until) {
    in.advance_to(host_now());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(in.state() == RunState::failed);
  CHECK_THAT(in.message(), Catch::Contains("stall.prog:1: movej([0.3, -1.4, 1.4, -1.5, -1.5708, 0.2]): the motion did "
                                           "not finish within its timeout of"));
  // Not before the timeout (planned x 1 + 0.5 s) ran out in host time.
  CHECK(std::chrono::steady_clock::now() - started >= std::chrono::milliseconds(500));
  bool stopped = false;
  for (const auto& script : fake.scripts()) stopped = stopped || script.find("stopj(") != std::string::npos;
  CHECK(stopped);
  CHECK((fake.joints() - fake_options.initial).norm() < 1e-9);  // it never moved
}
