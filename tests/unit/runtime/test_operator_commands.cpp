// The operator's command lines of aura-host --stdin.
#include <catch2/catch.hpp>

#include "aura/runtime/operator_commands.hpp"

using namespace aura::runtime;

TEST_CASE("operator lines: /recover and /stop are commands, other lines utterances") {
  auto recover = parse_operator_line("/recover", "stdin");
  REQUIRE(std::holds_alternative<Command>(recover));
  CHECK(std::holds_alternative<RecoverRobot>(std::get<Command>(recover)));
  auto stop = parse_operator_line("/stop", "stdin");
  REQUIRE(std::holds_alternative<Command>(stop));
  CHECK(std::holds_alternative<StopRobot>(std::get<Command>(stop)));

  auto said = parse_operator_line("bring the roller / the brush", "stdin");
  REQUIRE(std::holds_alternative<Command>(said));
  const auto& utterance = std::get<Utterance>(std::get<Command>(said));
  CHECK(utterance.text == "bring the roller / the brush");
  CHECK(utterance.source == "stdin");
  // "//" escapes an utterance that starts with "/".
  auto escaped = parse_operator_line("//recover is a word", "stdin");
  REQUIRE(std::holds_alternative<Command>(escaped));
  CHECK(std::get<Utterance>(std::get<Command>(escaped)).text == "/recover is a word");
}

TEST_CASE("operator lines: an unknown /word is an error naming the known commands, not an utterance") {
  for (const char* line : {"/reboot", "/recover now", "/", "/Stop"}) {
    INFO(line);
    auto parsed = parse_operator_line(line, "stdin");
    REQUIRE(std::holds_alternative<OperatorLineError>(parsed));
    CHECK_THAT(std::get<OperatorLineError>(parsed).message,
               Catch::Contains("a line that starts with / is a command (known: /recover, /stop, /teleop, /label)"));
  }
  CHECK(std::get<OperatorLineError>(parse_operator_line("/reboot now", "stdin")).message.rfind(
            "unknown operator command '/reboot':", 0) == 0);
}

TEST_CASE("operator lines: /teleop and /label switch the controller and label interventions") {
  const auto teleop = [](const char* line) { return std::get<Teleop>(std::get<Command>(parse_operator_line(line, "stdin"))); };
  CHECK(teleop("/teleop start").kind == Teleop::Kind::start);
  CHECK_FALSE(teleop("/teleop start").cancel_running);
  CHECK(teleop("/teleop start cancel").cancel_running);
  CHECK(teleop("/teleop end").kind == Teleop::Kind::end);
  CHECK(teleop("/teleop start").origin == "stdin");
  const Teleop label = teleop("/label add_resin");
  CHECK(label.kind == Teleop::Kind::label_start);
  CHECK(label.skill == "add_resin");
  CHECK(teleop("/label end").kind == Teleop::Kind::label_end);
  for (const char* line : {"/teleop", "/teleop go", "/label", "/label two words"}) {
    INFO(line);
    const auto parsed = parse_operator_line(line, "stdin");
    REQUIRE(std::holds_alternative<OperatorLineError>(parsed));
    CHECK_THAT(std::get<OperatorLineError>(parsed).message, Catch::Contains(std::string(line)));
  }
}
