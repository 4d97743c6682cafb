#include <catch2/catch.hpp>

#include "auraplug/intent/prompt.hpp"

using namespace aura::intent;

TEST_CASE("intent prompt: placeholders render; unknown and unterminated ones are refused with their line") {
  CHECK(check_template(kDefaultPrompt).empty());
  CHECK(render("Task {{task}}: {{sop}}.", {{"task", "tea"}, {"sop", "boil"}}) == "Task tea: boil.");
  const auto problems = check_template("one\n{{task}} {{tsak}}\nthree {{steps");
  REQUIRE(problems.size() == 2);
  CHECK(problems[0] ==
        "line 2: unknown placeholder {{tsak}}; known: {{task}}, {{sop}}, {{steps}}, {{state_schema}}, "
        "{{previous_state}}, {{perception}}, {{frames}}");
  CHECK(problems[1] == "line 3: \"{{\" without a closing \"}}\"");
}
