#include <catch2/catch.hpp>

#include <map>

#include "aura/action/program.hpp"

using namespace aura::action;

namespace {

const std::string kFixtures = std::string(AURA_SOURCE_DIR) + "/tests/fixtures/programs";

const NamedPositions& positions() {
  static const NamedPositions p = NamedPositions::load(kFixtures + "/named_positions.json");
  return p;
}

// Parses against the fixture positions, with in-memory sub-programs.
ParseResult parse(const std::string& text, std::map<std::string, std::string> parameters = {},
                  std::map<std::string, std::string> library = {}) {
  ParseOptions o;
  o.positions = &positions();
  o.parameters = std::move(parameters);
  o.resolver = [library](const std::string& name, const std::string&) -> std::optional<std::pair<std::string, std::string>> {
    const auto it = library.find(name);
    if (it == library.end()) return std::nullopt;
    return std::make_pair("lib/" + name + ".prog", it->second);
  };
  return parse_program(text, "test.prog", o);
}

// The one diagnostic of a program that must fail.
aura::Diagnostic only_error(const std::string& text, std::map<std::string, std::string> parameters = {},
                            std::map<std::string, std::string> library = {}) {
  const ParseResult r = parse(text, std::move(parameters), std::move(library));
  INFO(text);
  REQUIRE_FALSE(r.ok());
  REQUIRE(r.diagnostics.size() >= 1);
  return r.diagnostics.front();
}

template <class T>
const T& op(const Program& p, std::size_t i) {
  REQUIRE(i < p.steps.size());
  REQUIRE(std::holds_alternative<T>(p.steps[i].operation));
  return std::get<T>(p.steps[i].operation);
}

}  // namespace

TEST_CASE("the original instruction set parses unchanged") {
  const ParseResult r = parse(
      "# a comment\n"
      "\n"
      "movetojoint([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])   # trailing comment\n"
      "movetopose([0.4, -0.1, 0.3], [0, 1, 0, 0])\n"
      "wait(1.5)\n"
      "gripper(0.25)\n"
      "set_speed(0.5)\n"
      "opengripper\n"
      "closegripper\n");
  REQUIRE(r.ok());
  const Program& p = *r.program;
  REQUIRE(p.steps.size() == 7);
  CHECK(op<MoveJoints>(p, 0).target[1] == Approx(-1.57));
  CHECK(p.steps[0].line == 3);
  CHECK(p.steps[0].column == 1);
  CHECK(op<MovePose>(p, 1).target.position.x() == Approx(0.4));
  CHECK(op<MovePose>(p, 1).target.orientation.x() == Approx(1.0));
  CHECK(op<Wait>(p, 2).seconds == 1.5);
  CHECK(op<SetGripper>(p, 3).position == 0.25);
  CHECK(op<SetSpeed>(p, 4).fraction == 0.5);
  CHECK(op<SetGripper>(p, 5).position == 0.0);
  CHECK(op<SetGripper>(p, 6).position == 1.0);
}

TEST_CASE("extended instructions: named moves, aliases, moverelative, compliant, stop") {
  const ParseResult r = parse(
      "movej(home)\n"
      "movel(workplace_drop)\n"
      "movej([0, -1.57, 1.57, -1.57, -1.57, 0])\n"
      "movel([0.4, 0.1, 0.3], [1, 0, 0, 0])\n"
      "moverelative(home, up, 0.1)\n"
      "moverelative(home, right, 0.05)\n"
      "moverelative(home, [1, 1, 0], 0.02)\n"
      "compliant(on)\n"
      "compliant(off)\n"
      "stop\n");
  REQUIRE(r.ok());
  const Program& p = *r.program;
  CHECK(op<MoveNamedJoints>(p, 0).name == "home");
  CHECK(op<MoveNamedPose>(p, 1).name == "workplace_drop");
  op<MoveJoints>(p, 2);
  op<MovePose>(p, 3);
  CHECK(op<MoveRelative>(p, 4).offset.z() == Approx(0.1));
  CHECK(op<MoveRelative>(p, 5).offset.y() == Approx(-0.05));
  CHECK(op<MoveRelative>(p, 6).offset.x() == Approx(0.02 / std::sqrt(2.0)));
  CHECK(op<SetCompliant>(p, 7).on);
  CHECK_FALSE(op<SetCompliant>(p, 8).on);
  op<Stop>(p, 9);
}

TEST_CASE("every direction word maps to a base-frame axis") {
  CHECK(*direction_vector("up") == Eigen::Vector3d(0, 0, 1));
  CHECK(*direction_vector("down") == Eigen::Vector3d(0, 0, -1));
  CHECK(*direction_vector("forward") == Eigen::Vector3d(1, 0, 0));
  CHECK(*direction_vector("back") == Eigen::Vector3d(-1, 0, 0));
  CHECK(*direction_vector("left") == Eigen::Vector3d(0, 1, 0));
  CHECK(*direction_vector("right") == Eigen::Vector3d(0, -1, 0));
  CHECK_FALSE(direction_vector("sideways"));
}

TEST_CASE("if / elif / else / end compile to jumps") {
  const ParseResult r = parse(
      "if gripper_closed:\n"    // 0 JumpUnless -> 3
      "  opengripper\n"         // 1
      "elif near(home, 0.1):\n" // 2 Jump -> end, 3 JumpUnless -> 6
      "  movej(home)\n"         // 4
      "else:\n"                 // 5 Jump -> end
      "  wait(1)\n"             // 6
      "end\n"
      "if not gripper_open:\n"  // 7
      "  stop\n"                // 8
      "end\n");
  REQUIRE(r.ok());
  const Program& p = *r.program;
  REQUIRE(p.steps.size() == 9);
  const auto& first = op<JumpUnless>(p, 0);
  CHECK(first.condition.kind == Condition::Kind::gripper_closed);
  CHECK(first.target == 3);
  CHECK(op<Jump>(p, 2).target == 7);
  const auto& second = op<JumpUnless>(p, 3);
  CHECK(second.condition.kind == Condition::Kind::near);
  CHECK(second.condition.name == "home");
  CHECK(second.condition.tolerance == 0.1);
  CHECK(second.target == 6);
  CHECK(op<Jump>(p, 5).target == 7);
  const auto& third = op<JumpUnless>(p, 7);
  CHECK(third.condition.negated);
  CHECK(third.condition.kind == Condition::Kind::gripper_open);
  CHECK(third.target == 9);
}

TEST_CASE("parameters substitute {key} tokens in any argument") {
  const ParseResult r = parse(
      "movej({where})\n"
      "wait({t})\n"
      "moverelative({where}, {dir}, {d})\n"
      "if near({where}):\n"
      "end\n",
      {{"where", "home"}, {"t", "0.5"}, {"dir", "up"}, {"d", "0.1"}});
  REQUIRE(r.ok());
  CHECK(op<MoveNamedJoints>(*r.program, 0).name == "home");
  CHECK(r.program->steps[0].text == "movej(home)");
  CHECK(op<Wait>(*r.program, 1).seconds == 0.5);
  CHECK(op<MoveRelative>(*r.program, 2).offset.z() == Approx(0.1));
  CHECK(op<JumpUnless>(*r.program, 3).condition.name == "home");
}

TEST_CASE("a list-valued parameter fills a list argument") {
  const auto params = parameters_from_json(nlohmann::json{{"q", {0, -1.57, 1.57, -1.57, -1.57, 0}}, {"name", "home"}});
  CHECK(params.at("name") == "home");
  const ParseResult r = parse("movej({q})\n", params);
  REQUIRE(r.ok());
  CHECK(op<MoveJoints>(*r.program, 0).target[2] == Approx(1.57));
}

TEST_CASE("call inlines a sub-program with its parameters") {
  const ParseResult r = parse("call approach(target=home, height=0.05)\nopengripper\n", {{"speed", "0.3"}},
                              {{"approach", "set_speed({speed})\nmoverelative({target}, up, {height})\n"}});
  REQUIRE(r.ok());
  const Program& p = *r.program;
  REQUIRE(p.steps.size() == 5);
  CHECK(op<EnterCall>(p, 0).program == "approach");
  CHECK(op<SetSpeed>(p, 1).fraction == 0.3);  // the caller's parameters are inherited
  CHECK(op<MoveRelative>(p, 2).offset.z() == Approx(0.05));
  CHECK(p.steps[2].file == "lib/approach.prog");
  CHECK(p.steps[2].line == 2);
  CHECK(p.steps[2].program == "approach");
  op<ExitCall>(p, 3);
  op<SetGripper>(p, 4);
}

TEST_CASE("template check accepts unresolved tokens but still checks syntax") {
  ParseOptions o;
  o.positions = &positions();
  o.parameters = std::nullopt;
  CHECK(parse_program("movej({a})\nmoverelative({a}, up, {d})\nwait({t})\n", "t.prog", o).diagnostics.empty());
  const ParseResult bad = parse_program("movej({a}, home)\nwait(x{t})\n", "t.prog", o);
  CHECK(bad.diagnostics.size() == 1);
}

// ------------------------------------------------------------------------ errors

TEST_CASE("error: unknown instruction") {
  const auto d = only_error("movej(home)\n  fly(home)\n");
  CHECK(d.file == "test.prog");
  CHECK(d.line == 2);
  CHECK(d.column == 3);
  CHECK_THAT(d.message, Catch::Contains("unknown instruction 'fly'") && Catch::Contains("movetojoint"));
  CHECK_THAT(d.to_string(), Catch::StartsWith("test.prog:2:3: "));
}

TEST_CASE("error: wrong arity") {
  CHECK_THAT(only_error("wait(1, 2)\n").message, Catch::Contains("wait takes 1 argument, found 2"));
  CHECK_THAT(only_error("movetopose([0.4, 0, 0.3])\n").message, Catch::Contains("movetopose takes 2 arguments, found 1"));
  CHECK_THAT(only_error("moverelative(home, up)\n").message, Catch::Contains("takes 3 arguments"));
  CHECK_THAT(only_error("opengripper(1)\n").message, Catch::Contains("takes 0 arguments"));
  CHECK_THAT(only_error("wait\n").message, Catch::Contains("needs arguments"));
  CHECK_THAT(only_error("movetojoint([0, 0, 0, 0, 0])\n").message, Catch::Contains("found 5 numbers, expected a list of 6"));
  CHECK_THAT(only_error("near(home, 0.1, 2)\n").message, Catch::Contains("unknown instruction"));
  CHECK_THAT(only_error("if near(home, 0.1, 2):\nend\n").message, Catch::Contains("near takes 1 to 2 arguments"));
}

TEST_CASE("error: malformed values and punctuation") {
  CHECK_THAT(only_error("wait(soon)\n").message, Catch::Contains("found 'soon', expected a duration"));
  CHECK(only_error("wait(soon)\n").column == 6);
  CHECK_THAT(only_error("wait(-1)\n").message, Catch::Contains("expected a duration >= 0"));
  // 1e10 s once overflowed the conversion to nanoseconds and finished at once
  CHECK_THAT(only_error("wait(1e10)\n").message, Catch::Contains("found 1e+10 s, expected a duration of at most 3600 s"));
  CHECK_THAT(only_error("movej(home\n").message, Catch::Contains("unclosed '('"));
  CHECK_THAT(only_error("movej(home) now\n").message, Catch::Contains("expected the end of the line"));
  CHECK_THAT(only_error("movetojoint([0, 0, 0, 0, 0, 0)\n").message, Catch::Contains("unclosed '['"));
  CHECK_THAT(only_error("wait(1,,)\n").message, Catch::Contains("empty argument"));
  CHECK_THAT(only_error("movetojoint([0, 0, 0, 0, 0, 9])\n").message, Catch::Contains("joint limits"));
  CHECK_THAT(only_error("movetopose([3, 0, 0.3], [0, 1, 0, 0])\n").message, Catch::Contains("out of the UR5's reach"));
  CHECK_THAT(only_error("compliant(maybe)\n").message, Catch::Contains("expected on or off"));
  CHECK_THAT(only_error("moverelative(home, sideways, 0.1)\n").message, Catch::Contains("expected up, down"));
  CHECK_THAT(only_error("moverelative(home, [0, 0, 0], 0.1)\n").message, Catch::Contains("zero direction"));
  CHECK_THAT(only_error("moverelative(home, up, 3.0)\n").message, Catch::Contains("out of reach"));
  CHECK_THAT(only_error("if maybe:\nend\n").message, Catch::Contains("expected gripper_closed"));
  CHECK_THAT(only_error("if gripper_open\nend\n").message, Catch::Contains("':'"));
  CHECK_THAT(only_error("if near(home, -1):\nend\n").message, Catch::Contains("expected a value > 0"));
}

TEST_CASE("error: a quaternion that is not unit") {
  const auto d = only_error("movetopose([0.4, 0, 0.3], [1, 1, 0, 0])\n");
  CHECK_THAT(d.message, Catch::Contains("unit quaternion") && Catch::Contains("1.41421"));
  CHECK(d.column == 27);
  // Within tolerance 1e-3 is accepted.
  CHECK(parse("movetopose([0.4, 0, 0.3], [0.0005, 1.0004, 0, 0])\n").ok());
}

TEST_CASE("error: speed outside (0, 1]") {
  CHECK_THAT(only_error("set_speed(0)\n").message, Catch::Contains("found speed 0, expected a fraction in (0, 1]"));
  // 1e-300 once kept the arm busy forever
  CHECK_THAT(only_error("set_speed(1e-300)\n").message, Catch::Contains("expected at least 0.01"));
  CHECK_THAT(only_error("set_speed(1.5)\n").message, Catch::Contains("(0, 1]"));
  CHECK(parse("set_speed(1)\n").ok());
}

TEST_CASE("error: gripper value outside [0, 1]") {
  CHECK_THAT(only_error("gripper(1.2)\n").message, Catch::Contains("expected a closure in [0, 1]"));
  CHECK_THAT(only_error("gripper(-0.1)\n").message, Catch::Contains("[0, 1]"));
}

TEST_CASE("error: unknown name") {
  const auto d = only_error("movej(kitchen)\n");
  CHECK_THAT(d.message, Catch::Contains("unknown named position 'kitchen'"));
  CHECK(d.column == 7);
  CHECK_THAT(only_error("moverelative(kitchen, up, 0.1)\n").message, Catch::Contains("'kitchen'"));
  CHECK_THAT(only_error("if near(kitchen):\nend\n").message, Catch::Contains("'kitchen'"));
  CHECK_THAT(only_error("call nowhere\n").message, Catch::Contains("no program 'nowhere'"));
}

TEST_CASE("error: unbalanced if / end") {
  CHECK_THAT(only_error("end\n").message, Catch::Contains("'end' without 'if'"));
  CHECK_THAT(only_error("else:\n").message, Catch::Contains("'else' without 'if'"));
  CHECK_THAT(only_error("elif gripper_open:\n").message, Catch::Contains("'elif' without 'if'"));
  const auto open = only_error("wait(1)\nif gripper_open:\n  wait(1)\n");
  CHECK(open.line == 2);
  CHECK_THAT(open.message, Catch::Contains("never closed"));
  CHECK_THAT(only_error("if gripper_open:\nelse:\nelif gripper_closed:\nend\n").message, Catch::Contains("'elif' after 'else'"));
  CHECK_THAT(only_error("if gripper_open:\nelse:\nelse:\nend\n").message, Catch::Contains("second 'else'"));
}

TEST_CASE("error: recursion") {
  const auto d = only_error("call a\n", {}, {{"a", "wait(1)\ncall b\n"}, {"b", "call a\n"}});
  CHECK_THAT(d.message, Catch::Contains("recursive call: test -> a -> b -> a"));
  CHECK(d.file == "lib/b.prog");
  CHECK_THAT(only_error("call self\n", {}, {{"self", "call self\n"}}).message, Catch::Contains("recursive"));
}

TEST_CASE("error: a missing parameter") {
  const auto d = only_error("movej(home)\nmoverelative(home, up, {lift})\n", {{"item", "bottle"}});
  CHECK(d.line == 2);
  CHECK(d.column == 24);
  CHECK_THAT(d.message, Catch::Contains("missing parameter 'lift'") && Catch::Contains("given: item"));
  CHECK_THAT(only_error("wait({t)\n").message, Catch::Contains("unclosed '{'"));
  CHECK_THAT(only_error("call sub(x=1, x=2)\n", {}, {{"sub", "wait({x})\n"}}).message, Catch::Contains("given twice"));
  // A sub-program reports its missing parameter in its own file, plus a note at the call.
  const ParseResult r = parse("call sub(y=1)\n", {}, {{"sub", "wait({x})\n"}});
  REQUIRE(r.diagnostics.size() == 2);
  CHECK(r.diagnostics[0].file == "lib/sub.prog");
  CHECK(r.diagnostics[1].file == "test.prog");
}

TEST_CASE("a program with any error is refused whole, with every error reported") {
  const ParseResult r = parse("movej(home)\nwait(-1)\nopengripper\ngripper(2)\nfly\n");
  CHECK_FALSE(r.program);
  REQUIRE(r.diagnostics.size() == 3);
  CHECK(r.diagnostics[0].line == 2);
  CHECK(r.diagnostics[1].line == 4);
  CHECK(r.diagnostics[2].line == 5);
}

TEST_CASE("the fixture programs parse from disk with the sibling-file resolver") {
  ParseOptions o;
  o.positions = &positions();
  o.parameters = std::map<std::string, std::string>{{"source", "storage_pick"}, {"destination", "workplace_drop"}, {"lift", "0.1"}};
  const ParseResult r = load_program(kFixtures + "/pick_and_place.prog", o);
  for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
  REQUIRE(r.ok());
  bool inlined = false;
  for (const Step& s : r.program->steps) inlined |= s.program == "place";
  CHECK(inlined);
  CHECK_FALSE(load_program(kFixtures + "/does_not_exist.prog", o).ok());
}
