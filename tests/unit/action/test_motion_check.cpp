#include <catch2/catch.hpp>

#include <numbers>

#include <nlohmann/json.hpp>

#include "aura/action/collision_scene.hpp"
#include "aura/action/motion_check.hpp"
#include "aura/action/program.hpp"

using namespace aura;
using namespace aura::action;

namespace {

constexpr double kPi = std::numbers::pi;

Joints reach(double base) {
  Joints q;
  q << base, -1.2, 1.6, -1.97, -kPi / 2, 0.0;
  return q;
}

NamedPositions positions() {
  NamedPositions p;
  p.set("left", NamedPosition{reach(-0.8), std::nullopt});
  p.set("right", NamedPosition{reach(0.8), std::nullopt});
  p.set("front", NamedPosition{reach(0.0), std::nullopt});
  return p;
}

// A board where the arm reaches at base angle 0 (the tool tip's path), as in the test task.
CollisionScene board_scene() {
  CollisionScene scene;
  SceneBox b;
  b.name = "shelf";
  b.pose.translation() = Eigen::Vector3d(-0.61, -0.11, 0.3);
  b.size = Eigen::Vector3d(0.1, 0.02, 0.6);
  scene.boxes.push_back(b);
  return scene;
}

Program parse(const std::string& text, const NamedPositions& p) {
  ParseOptions options;
  options.positions = &p;
  ParseResult r = parse_program(text, "sweep.prog", options);
  INFO(join_diagnostics(r.diagnostics));
  REQUIRE(r.program);
  return *r.program;
}

std::vector<Diagnostic> scene_errors(const nlohmann::json& doc) {
  try {
    collision_scene_from_json(doc, "collision_scene.json", std::nullopt, NamedPositions{});
  } catch (const DiagnosticError& e) {
    return e.diagnostics();
  }
  return {};
}

}  // namespace

TEST_CASE("a joint move through a board is refused with program, line, segment, bodies and clearance") {
  const NamedPositions p = positions();
  CollisionChecker checker(board_scene());
  const Program program = parse("movej(left)\nset_speed(0.5)\nmovej(right)\n", p);
  MotionCheckOptions o;
  o.start = reach(-0.8);
  const MotionCheckResult r = check_motions(program, p, checker, o);
  REQUIRE(r.diagnostics.size() == 1);
  const Diagnostic& d = r.diagnostics[0];
  CHECK(d.file == "sweep.prog");
  CHECK(d.line == 3);
  CHECK(d.column == 1);
  INFO(d.message);
  CHECK(d.message.rfind("program sweep, segment 2 (movej(right)): ", 0) == 0);
  CHECK(d.message.find(" collides with shelf (clearance -0.") != std::string::npos);
  CHECK(d.message.find("% of the segment") != std::string::npos);
  CHECK(r.motions == 2);

  // Without the board, the same program is clear.
  CollisionChecker empty(CollisionScene{});
  const MotionCheckResult clear = check_motions(program, p, empty, o);
  CHECK(clear.diagnostics.empty());
  CHECK(clear.min_clearance > 0.0);
}

TEST_CASE("the first motion from an unknown start is checked at its target only") {
  const NamedPositions p = positions();
  CollisionChecker checker(board_scene());
  const Program program = parse("movej(right)\n", p);
  CHECK(check_motions(program, p, checker, {}).diagnostics.empty());
  MotionCheckOptions o;
  o.start = reach(-0.8);  // from the left: through the board
  CHECK(check_motions(program, p, checker, o).diagnostics.size() == 1);
}

TEST_CASE("a linear move to a pose out of reach is refused at its line and column") {
  NamedPositions p = positions();
  Pose far;
  far.position = Eigen::Vector3d(-1.5, -0.109, 0.3);
  far.orientation = Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
  p.set("far", NamedPosition{std::nullopt, far});
  CollisionChecker checker(CollisionScene{});
  MotionCheckOptions o;
  o.start = reach(0.0);
  const MotionCheckResult r = check_motions(parse("movej(front)\nset_speed(0.1)\n  movel(far)\n", p), p, checker, o);
  REQUIRE(r.diagnostics.size() == 1);
  CHECK(r.diagnostics[0].line == 3);
  CHECK(r.diagnostics[0].column == 3);
  INFO(r.diagnostics[0].message);
  CHECK(r.diagnostics[0].message.find("segment 2") != std::string::npos);
  CHECK(r.diagnostics[0].message.find("out of reach: the line leaves the workspace at") != std::string::npos);

  // At full speed the same line already needs a joint faster than its limit on the way.
  const MotionCheckResult fast = check_motions(parse("movej(front)\nmovel(far)\n", p), p, checker, o);
  REQUIRE(fast.diagnostics.size() == 1);
  INFO(fast.diagnostics[0].message);
  CHECK(fast.diagnostics[0].message.find("at speed 1.000 the line needs joint 3 at ") != std::string::npos);
  CHECK(fast.diagnostics[0].message.find("above its limit 1.050 rad/s") != std::string::npos);
}

TEST_CASE("a closed gripper carries the held object, which alone hits a low block") {
  const NamedPositions p = positions();
  const Eigen::Isometry3d flange = ur5::forward(reach(0.0));
  CollisionScene scene;
  SceneBox block;
  block.name = "block";
  // Just beyond the tool tip (0.16 m) at the middle of the sweep, within a long held part's reach.
  block.pose.translation() = flange * Eigen::Vector3d(0.0, 0.0, 0.27);
  block.size = Eigen::Vector3d(0.1, 0.1, 0.04);
  scene.boxes.push_back(block);
  CollisionChecker checker(scene);
  MotionCheckOptions o;
  o.start = reach(-0.8);
  HeldObject part;
  part.name = "long_part";
  part.size = Eigen::Vector3d(0.04, 0.04, 0.2);
  part.offset = Eigen::Vector3d(0.0, 0.0, 0.2);
  o.held_when_closed = part;

  CHECK(check_motions(parse("movej(right)\n", p), p, checker, o).diagnostics.empty());
  const MotionCheckResult r = check_motions(parse("closegripper\nmovej(right)\n", p), p, checker, o);
  REQUIRE(r.diagnostics.size() == 1);
  CHECK(r.diagnostics[0].message.find("long_part collides with block") != std::string::npos);
  CHECK_FALSE(checker.scene().held.has_value());  // restored
  // The gripper opened again before the move: nothing held.
  CHECK(check_motions(parse("closegripper\nopengripper\nmovej(right)\n", p), p, checker, o).diagnostics.empty());
}

TEST_CASE("if/else on the gripper follows the branch the gripper state decides") {
  const NamedPositions p = positions();
  CollisionChecker checker(board_scene());
  MotionCheckOptions o;
  o.start = reach(-0.8);
  // The gripper is open: the else branch (through the board) runs.
  const Program program = parse("if gripper_closed:\n  movej(left)\nelse:\n  movej(right)\nend\n", p);
  const MotionCheckResult r = check_motions(program, p, checker, o);
  REQUIRE(r.diagnostics.size() == 1);
  CHECK(r.diagnostics[0].line == 4);
  o.start_gripper = 1.0;
  CHECK(check_motions(program, p, checker, o).diagnostics.empty());
}

TEST_CASE("template programs: motions to unresolved {key} positions are not checked") {
  const NamedPositions p = positions();
  CollisionChecker checker(board_scene());
  ParseOptions options;
  options.positions = &p;
  options.parameters = std::nullopt;
  const ParseResult parsed = parse_program("movej({target})\nmovej(right)\n", "t.prog", options);
  REQUIRE(parsed.program);
  MotionCheckOptions o;
  o.start = reach(-0.8);
  // The unresolved move leaves the arm's configuration unknown: right is checked at its target.
  CHECK(check_motions(*parsed.program, p, checker, o).diagnostics.empty());
}

TEST_CASE("a NaN or out-of-range speed is refused by the parser at line and column") {
  const NamedPositions p = positions();
  ParseOptions options;
  options.positions = &p;
  for (const char* text : {"movej(left)\nset_speed(nan)\n", "movej(left)\nset_speed(1.5)\n", "movej(left)\nset_speed(-0.2)\n"}) {
    const ParseResult r = parse_program(text, "s.prog", options);
    CHECK_FALSE(r.ok());
    REQUIRE_FALSE(r.diagnostics.empty());
    CHECK(r.diagnostics[0].line == 2);
    CHECK(r.diagnostics[0].column == 11);
  }
}

TEST_CASE("named positions are checked against the scene") {
  NamedPositions p = positions();
  CollisionScene scene;
  SceneBox box;
  box.name = "crate";
  box.pose.translation() = ur5::forward(reach(0.8)).translation();
  box.size = Eigen::Vector3d::Constant(0.1);
  scene.boxes.push_back(box);
  const CollisionChecker checker(scene);
  const auto d = check_named_positions(p, checker, "named_positions.json");
  REQUIRE(d.size() == 1);
  CHECK(d[0].pointer == "/positions/right");
  CHECK(d[0].message.find("collides with crate") != std::string::npos);
}

TEST_CASE("collision_scene.json: a valid scene and each mistake with its pointer") {
  const nlohmann::json good = {
      {"boxes", {{{"name", "shelf"}, {"center_m", {-0.6, 0.0, 0.3}}, {"size_m", {0.1, 0.02, 0.6}}}}},
      {"cylinders", {{{"name", "kettle"}, {"center_m", {-0.4, 0.2, 0.1}}, {"radius_m", 0.08}, {"height_m", 0.2}}}},
      {"planes", {{{"name", "table"}, {"normal", {0, 0, 1}}, {"offset_m", -0.05}}}},
      {"tool", {{"length_m", 0.2}, {"radius_m", 0.04}}},
      {"held_object", {{"name", "bottle"}, {"size_m", {0.07, 0.07, 0.2}}, {"offset_m", {0, 0, 0.15}}}},
      {"allowed", nlohmann::json::array({nlohmann::json::array({"tool", "kettle"})})},
      {"margin_m", 0.01}};
  const TaskCollisionScene s = collision_scene_from_json(good, "collision_scene.json", std::nullopt, NamedPositions{});
  CHECK(s.scene.boxes.size() == 1);
  CHECK(s.scene.cylinders.size() == 1);
  CHECK(s.scene.planes.size() == 1);
  CHECK(s.scene.tool.length == 0.2);
  CHECK(s.held_when_closed.name == "bottle");
  CHECK(s.options.margin == 0.01);
  CHECK(s.scene.allowed.size() == 1);

  auto first = [](const std::vector<Diagnostic>& d) { return d.empty() ? std::string() : d[0].pointer + ": " + d[0].message; };
  CHECK(first(scene_errors({{"boxes", {{{"name", "b"}, {"center_m", {0, 0, 0}}, {"size_m", {0.1, -1, 0.1}}}}}})) ==
        "/boxes/0/size_m/1: found -1, expected a number in [0.0001, 100]");
  CHECK(first(scene_errors({{"boxs", nlohmann::json::array()}})).rfind("/boxs: unknown field \"boxs\"", 0) == 0);
  CHECK(first(scene_errors({{"planes", {{{"name", "p"}, {"normal", {0, 0, 0}}, {"offset_m", 0}}}}})) ==
        "/planes/0/normal: expected a unit normal (length 1), found length 0.000000");
  CHECK(first(scene_errors({{"boxes", {{{"name", "forearm"}, {"center_m", {0, 0, 0}}, {"size_m", {1, 1, 1}}}}}})) ==
        "/boxes/0/name: \"forearm\" names an arm body; expected another name");
  CHECK(first(scene_errors({{"allowed", nlohmann::json::array({nlohmann::json::array({"tool", "nothing"})})}})).rfind("/allowed/0/1: unknown body \"nothing\"", 0) == 0);
  CHECK(first(scene_errors({{"margin_m", "big"}})) == "/margin_m: found string \"big\", expected a number in [0, 0.2]");
}

TEST_CASE("support slabs: each region's top lies the gap below the lowest fingertip above it") {
  NamedPositions p;
  Joints q = reach(0.0);
  p.set("pick", NamedPosition{q, std::nullopt});
  const Eigen::Vector3d tip = ur5::forward(q) * Eigen::Vector3d(0.0, 0.0, 0.16);
  const std::vector<SupportRegion> regions{{"table", tip.head<2>(), Eigen::Vector2d(0.3, 0.3)},
                                           {"far_away", Eigen::Vector2d(3.0, 3.0), Eigen::Vector2d(0.1, 0.1)}};
  const auto slabs = support_slabs(regions, p, ToolVolume{0.16, 0.05});
  REQUIRE(slabs.size() == 3);  // two regions and the floor
  CHECK(slabs[0].name == "table");
  CHECK(slabs[0].pose.translation().z() + 0.5 * slabs[0].size.z() == Approx(tip.z() - 0.02));
  CHECK(slabs[1].pose.translation().z() == Approx(slabs[0].pose.translation().z()));  // the lowest surface
  CHECK(slabs[2].name == "floor");
  // The tip is above the base's mounting plane here: the floor stays at z = 0.
  REQUIRE(tip.z() - 0.02 > 0.0);
  CHECK(slabs[2].pose.translation().z() + 0.5 * slabs[2].size.z() == Approx(0.0).margin(1e-12));
  // The position itself clears its derived surface.
  CollisionScene scene;
  scene.boxes = {slabs[0], slabs[2]};
  CHECK_FALSE(CollisionChecker(scene).check(q).collides);
}
