// Joint-space planning with OMPL around FCL-checked obstacles (motion_plan.hpp), the
// plan= argument of movej, and planned paths run by the interpreter (motion_guard.hpp).
#include <catch2/catch.hpp>

#include <filesystem>
#include <limits>
#include <memory>

#include "aura/action/interpreter.hpp"
#include "aura/action/motion_guard.hpp"
#include "aura/action/motion_plan.hpp"
#include "aura/action/sim_robot.hpp"
#include "aura/action/task_motion_check.hpp"
#include "motion_plan_scene.hpp"

using namespace aura::action;
using namespace aura::action::test;
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kMs = 1'000'000;

// Every segment of `path` checked by a checker of its own, at half the planner's resolution.
void require_collision_free(const std::vector<Joints>& path) {
  CollisionOptions fine;
  fine.resolution = 0.005;
  const CollisionChecker independent(pillar_scene(), fine);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const SegmentReport r = independent.check_segment(path[i - 1], path[i]);
    INFO("segment " << i << ": " << r.closest.body_a << " vs " << r.closest.body_b << " at " << r.closest.clearance);
    REQUIRE_FALSE(r.collides);
    CHECK(r.samples > 10);
  }
}

Program compile(const std::string& text, const NamedPositions& named) {
  ParseOptions o;
  o.positions = &named;
  ParseResult r = parse_program(text, "inline.prog", o);
  for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
  REQUIRE(r.ok());
  return std::move(*r.program);
}

std::string joints_arg(const Joints& q) {
  std::string s = "[";
  for (int i = 0; i < 6; ++i) {
    if (i) s += ", ";
    s += std::to_string(q[i]);
  }
  return s + "]";
}

}  // namespace

TEST_CASE("a pillar between q0 and q1: the straight move collides, the planned path does not") {
  const CollisionChecker checker(pillar_scene());
  REQUIRE_FALSE(checker.check(pillar_q0()).collides);
  REQUIRE_FALSE(checker.check(pillar_q1()).collides);
  const SegmentReport direct = checker.check_segment(pillar_q0(), pillar_q1());
  REQUIRE(direct.collides);
  CHECK(direct.closest.body_b == "pillar");

  const PlanResult r = plan_joint_path(pillar_q0(), pillar_q1(), planning_checks(checker), plan_options_for(checker, {}));
  INFO(r.reason);
  REQUIRE(r.ok());
  CHECK(r.reason.empty());
  REQUIRE(r.waypoints.size() >= 3);  // the straight line is not it
  CHECK(r.waypoints.front() == pillar_q0());
  CHECK(r.waypoints.back() == pillar_q1());
  const JointLimits limits = JointLimits::ur5();
  for (const Joints& q : r.waypoints) CHECK(limits.contains(q));
  CHECK(r.raw_waypoints >= 2);
  CHECK(r.length_rad >= (pillar_q1() - pillar_q0()).norm());
  CHECK(r.clearance_checks > 0);
  require_collision_free(r.waypoints);
}

TEST_CASE("the same seed gives the same path; another seed a valid one") {
  const CollisionChecker checker(pillar_scene());
  PlanOptions o = plan_options_for(checker, {});
  o.seed = 7;
  const PlanResult a = plan_joint_path(pillar_q0(), pillar_q1(), planning_checks(checker), o);
  const PlanResult b = plan_joint_path(pillar_q0(), pillar_q1(), planning_checks(checker), o);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(a.waypoints.size() == b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) CHECK(a.waypoints[i] == b.waypoints[i]);
  CHECK(a.clearance_checks == b.clearance_checks);

  o.seed = 8;
  const PlanResult c = plan_joint_path(pillar_q0(), pillar_q1(), planning_checks(checker), o);
  REQUIRE(c.ok());
  require_collision_free(c.waypoints);
}

TEST_CASE("a goal inside an obstacle is refused with the bodies named") {
  const CollisionChecker checker(pillar_scene());
  REQUIRE(checker.check(inside_pillar()).collides);
  const PlanResult r = plan_joint_path(pillar_q0(), inside_pillar(), planning_checks(checker), plan_options_for(checker, {}));
  CHECK_FALSE(r.ok());
  CHECK(r.waypoints.empty());
  CHECK_THAT(r.reason, Catch::Contains("the goal configuration") && Catch::Contains("collides") && Catch::Contains("pillar"));
}

TEST_CASE("start or goal outside the joint limits is refused, naming the joint") {
  const CollisionChecker checker(pillar_scene());
  Joints far = pillar_q1();
  far[2] = 7.0;
  const PlanResult r = plan_joint_path(pillar_q0(), far, planning_checks(checker), plan_options_for(checker, {}));
  CHECK_FALSE(r.ok());
  CHECK_THAT(r.reason, Catch::Contains("the goal joint 3") && Catch::Contains("outside its limits"));
}

TEST_CASE("no path within the time limit: a wall across joint 1 fails with the reason") {
  // A validity callback of its own: every configuration with |q1| < 0.3 is blocked, so no
  // path from q1 = -1 to q1 = +1 exists within the span. The clearance is the joint-space
  // distance to the wall in metres of arm motion (a true lower bound, as the planner needs).
  PlanningChecks wall;
  const double reach_1 = joint_reach(ToolVolume{})[0];
  wall.clearance = [reach_1](const Joints& q) { return (std::abs(q[0]) - 0.3) * reach_1; };
  PlanOptions o;
  o.time_limit_s = 0.2;
  o.span_rad = 1.0;  // [-2, 2] on joint 1: no way round the other side
  Joints a = pillar_q0(), b = pillar_q0();
  a[0] = -1.0;
  b[0] = 1.0;
  const PlanResult r = plan_joint_path(a, b, wall, o);
  CHECK_FALSE(r.ok());
  CHECK_THAT(r.reason, Catch::Contains("no collision-free path found within 0.2 s"));
  CHECK(r.planning_time_s >= 0.2);
}

TEST_CASE("a validity callback alone: the planned path stays out of a joint-space box") {
  // Blocked: q1 in (-0.3, 0.3) while q2 > -1.6 (the arm low); free above. Clearance is a
  // true joint-space distance scaled to metres, so the conservative steps hold.
  PlanningChecks box;
  const Joints reach = joint_reach(ToolVolume{});
  box.clearance = [reach](const Joints& q) {
    const double dx = std::abs(q[0]) - 0.3, dy = -1.6 - q[1];
    if (dx < 0 && dy < 0) return -0.05;
    return std::max(dx * reach[0], dy * reach[1]);
  };
  Joints a = pillar_q0(), b = pillar_q0();
  a[0] = -1.0;
  b[0] = 1.0;
  PlanOptions o;
  o.span_rad = 1.0;
  const PlanResult r = plan_joint_path(a, b, box, o);
  INFO(r.reason);
  REQUIRE(r.ok());
  for (std::size_t i = 1; i < r.waypoints.size(); ++i)
    for (int k = 0; k <= 200; ++k) {
      const Joints q = r.waypoints[i - 1] + (k / 200.0) * (r.waypoints[i] - r.waypoints[i - 1]);
      CHECK(box.clearance(q) >= 0.0);
    }
  std::size_t n = 0;
  CHECK_FALSE(segment_valid(a, b, box, o, &n));
  CHECK(n >= 2);
}

TEST_CASE("movej's plan= argument") {
  NamedPositions named;
  named.set("home", NamedPosition{pillar_q0(), std::nullopt});
  SECTION("plan=true, plan=false, none") {
    const Program p = compile("movej(home, plan=true)\nmovetojoint(" + joints_arg(pillar_q1()) +
                                  ", plan=false)\nmovej(home)\nmovej(" + joints_arg(pillar_q1()) + ",  plan = true )",
                              named);
    REQUIRE(p.steps.size() == 4);
    CHECK(std::get<MoveNamedJoints>(p.steps[0].operation).plan == std::optional<bool>(true));
    CHECK(std::get<MoveJoints>(p.steps[1].operation).plan == std::optional<bool>(false));
    CHECK_FALSE(std::get<MoveNamedJoints>(p.steps[2].operation).plan.has_value());
    CHECK(std::get<MoveJoints>(p.steps[3].operation).plan == std::optional<bool>(true));
  }
  SECTION("mistakes are reported at their column") {
    ParseOptions o;
    o.positions = &named;
    const ParseResult r = parse_program("movej(home, plan=maybe)\nmovej(home, speed=1)\nmovej(home, plan=true, 3)\n", "x.prog", o);
    REQUIRE(r.diagnostics.size() == 3);
    CHECK(r.diagnostics[0].line == 1);
    CHECK(r.diagnostics[0].column == 18);
    CHECK_THAT(r.diagnostics[0].message, Catch::Contains("'maybe' for plan, expected true or false"));
    CHECK_THAT(r.diagnostics[1].message, Catch::Contains("expected plan=true or plan=false"));
    CHECK_THAT(r.diagnostics[2].message, Catch::Contains("takes 1 to 2 arguments, found 3"));
  }
  SECTION("a template accepts plan={key}") {
    ParseOptions o;
    o.parameters.reset();
    const ParseResult r = parse_program("movej({where}, plan={p})\n", "t.prog", o);
    CHECK(r.ok());
  }
}

TEST_CASE("the interpreter runs the planned path, and refuses the colliding move without planning") {
  auto checker = std::make_shared<const CollisionChecker>(pillar_scene());
  NamedPositions named;
  named.set("goal", NamedPosition{pillar_q1(), std::nullopt});
  SimConfig sc;
  sc.initial_joints = pillar_q0();

  SECTION("plan=true: the arm arrives at the goal along a collision-free path") {
    SimulatedUr5 sim(sc, 0);
    InterpreterOptions io;
    io.joint_move = make_motion_guard(checker, {});
    Interpreter in(compile("movej(goal, plan=true)\n", named), sim, named, io);
    std::int64_t now = 0;
    double worst = std::numeric_limits<double>::infinity();
    while (!is_terminal(in.state()) && now < 120'000 * kMs) {
      now += 40 * kMs;
      in.advance_to(now);
      worst = std::min(worst, checker->check(sim.state().joints).clearance);
    }
    INFO(in.message());
    REQUIRE(in.state() == RunState::succeeded);
    CHECK((sim.state().joints - pillar_q1()).cwiseAbs().maxCoeff() < 1e-6);
    CHECK(worst > -0.005);  // the arm's own states, sampled every 40 ms, stayed out of the pillar
    REQUIRE(in.events().size() == 1);
    const ProgramEvent& e = in.events()[0];
    CHECK(e.result == "ok");
    REQUIRE(e.path.size() >= 3);
    CHECK(e.path.front() == pillar_q0());
    CHECK(e.path.back() == pillar_q1());
    require_collision_free(e.path);
  }
  SECTION("no plan= and planning off by default: refused before the arm moves") {
    SimulatedUr5 sim(sc, 0);
    InterpreterOptions io;
    io.joint_move = make_motion_guard(checker, {});
    Interpreter in(compile("movej(goal)\n", named), sim, named, io);
    in.advance_to(100 * kMs);
    REQUIRE(in.state() == RunState::failed);
    CHECK_THAT(in.message(), Catch::Contains("inline.prog:1: movej(goal)") && Catch::Contains("pillar") &&
                                 Catch::Contains("clearance") && Catch::Contains("plan=true"));
    CHECK(sim.state().joints == pillar_q0());
  }
  SECTION("planning on by default, plan=false overrides it") {
    SimulatedUr5 sim(sc, 0);
    InterpreterOptions io;
    MotionGuardOptions mg;
    mg.plan_by_default = true;
    io.joint_move = make_motion_guard(checker, mg);
    Interpreter in(compile("movej(goal, plan=false)\n", named), sim, named, io);
    in.advance_to(100 * kMs);
    CHECK(in.state() == RunState::failed);
  }
  SECTION("a goal inside the pillar: the skill fails with the planner's reason") {
    named.set("inside", NamedPosition{inside_pillar(), std::nullopt});
    SimulatedUr5 sim(sc, 0);
    InterpreterOptions io;
    io.joint_move = make_motion_guard(checker, {});
    Interpreter in(compile("movej(inside, plan=true)\n", named), sim, named, io);
    in.advance_to(100 * kMs);
    REQUIRE(in.state() == RunState::failed);
    CHECK_THAT(in.message(), Catch::Contains("planning found no path") && Catch::Contains("the goal configuration"));
    CHECK(sim.state().joints == pillar_q0());
  }
}

TEST_CASE("the shelf test task with plan=true: the motion check passes through a planned path, which runs") {
  const fs::path task = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/tasks/shelf_planned";
  const NamedPositions named = NamedPositions::load(task / "named_positions.json");
  TaskMotionChecker motions(task, named);
  REQUIRE(motions.source() == "collision_scene.json");
  ParseOptions po;
  po.positions = &named;
  const ParseResult parsed = load_program(task / "programs/sweep_planned.prog", po);
  REQUIRE(parsed.ok());
  const Joints home = *named.find("home")->joints;

  // Checked from home, as the executor checks before the robot moves: the plan=true move
  // collides straight and is planned; without plan=true it is refused.
  const MotionCheckResult checked = motions.check(*parsed.program, home);
  for (const auto& d : checked.diagnostics) UNSCOPED_INFO(d.to_string());
  CHECK(checked.diagnostics.empty());
  CHECK(checked.planned == 1);
  Program straight = *parsed.program;
  std::get<MoveNamedJoints>(straight.steps.back().operation).plan = false;
  const MotionCheckResult refused = motions.check(straight, home);
  REQUIRE(refused.diagnostics.size() == 1);
  CHECK_THAT(refused.diagnostics[0].message, Catch::Contains("shelf"));

  // Run on the twin through the guard over the same checker.
  SimConfig sc;
  sc.initial_joints = home;
  SimulatedUr5 sim(sc, 0);
  InterpreterOptions io;
  io.joint_move = make_motion_guard([&motions]() -> const CollisionChecker& { return motions.checker(); }, {});
  Interpreter in(*parsed.program, sim, named, io);
  std::int64_t now = 0;
  while (!is_terminal(in.state()) && now < 120'000 * kMs) {
    now += 100 * kMs;
    in.advance_to(now);
  }
  INFO(in.message());
  REQUIRE(in.state() == RunState::succeeded);
  CHECK((sim.state().joints - *named.find("right_of_shelf")->joints).cwiseAbs().maxCoeff() < 1e-6);
  const ProgramEvent& planned = in.events().back();
  REQUIRE(planned.path.size() >= 3);
  CHECK(planned.path.front() == *named.find("left_of_shelf")->joints);
  CHECK(planned.path.back() == *named.find("right_of_shelf")->joints);
  // Independently: the task's scene in a checker of its own, at a finer resolution.
  auto scene = load_task_collision_scene(task, named);
  REQUIRE(scene);
  scene->options.resolution = 0.005;
  const CollisionChecker independent(scene->scene, scene->options);
  CHECK(independent.check_segment(planned.path.front(), planned.path.back()).collides);
  const SegmentReport along = independent.check_path(planned.path);
  INFO(along.closest.body_a << " vs " << along.closest.body_b << " at " << along.closest.clearance);
  CHECK_FALSE(along.collides);
}
