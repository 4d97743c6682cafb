// Messages that do not mislead (#19): a name with invalid UTF-8 is shown escaped, not cut
// or passed raw; YAML nested past yaml-cpp's own guard gives a depth error, not "bad file";
// a task_dag.json whose root is not an object is one error, not a cascade of errors about
// robot_skills.json and the profile.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "aura/json/diagnostic.hpp"
#include "aura/task/loader.hpp"
#include "task_fixture.hpp"

using aura::Diagnostic;

namespace {

const std::filesystem::path kSource(AURA_SOURCE_DIR);

std::vector<Diagnostic> diagnostics_of(const std::filesystem::path& dir) {
  try {
    aura::task::load_task(dir);
  } catch (const aura::DiagnosticError& e) {
    return e.diagnostics();
  }
  return {};
}

std::string all_text(const std::filesystem::path& dir) {
  try {
    aura::task::load_task(dir);
  } catch (const aura::DiagnosticError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST_CASE("printable_text escapes invalid UTF-8, NUL and ESC and keeps the rest", "[task][messages]") {
  using aura::printable_text;
  CHECK(printable_text("step_\xC3") == "step_\\xC3");                       // a cut sequence
  CHECK(printable_text("a\xFF" "b") == "a\\xFFb");                          // never valid
  CHECK(printable_text("\xC0\xAF") == "\\xC0\\xAF");                        // an overlong '/'
  CHECK(printable_text("\xED\xA0\x80") == "\\xED\\xA0\\x80");               // a surrogate
  CHECK(printable_text(std::string("nul\0end", 7)) == "nul\\x00end");
  CHECK(printable_text("\x1B[2Jclear") == "\\x1B[2Jclear");                // no terminal escapes
  CHECK(printable_text("caf\xC3\xA9 \xE2\x86\x92 \xF0\x9F\x8D\xB5") == "caf\xC3\xA9 \xE2\x86\x92 \xF0\x9F\x8D\xB5");
  CHECK(printable_text("tab\tand\nnewline") == "tab\tand\nnewline");
  const Diagnostic d{"f.json", "/nodes/0/id", 0, 0, "found \"step_\xC3\" twice"};
  CHECK(d.to_string() == "f.json: /nodes/0/id: found \"step_\\xC3\" twice");
}

TEST_CASE("a JSON name with invalid UTF-8 is reported escaped, whole", "[task][messages]") {
  TaskCopy copy(kSource / "tasks/hand_layup", "invalid_utf8_name");
  std::string dag;
  {
    std::ifstream in(copy.dir() / "task_dag.json", std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    dag = s.str();
  }
  const auto at = dag.find("\"id\": \"");
  REQUIRE(at != std::string::npos);
  dag.insert(at + 7, "step_\xC3_tail");
  copy.write("task_dag.json", dag);
  const std::string text = all_text(copy.dir());
  REQUIRE_FALSE(text.empty());
  CHECK(text == aura::printable_text(text));  // nothing raw reaches the terminal
  CHECK_THAT(text, Catch::Contains("task_dag.json"));
  CHECK_THAT(text, Catch::Contains("UTF-8"));
  CHECK_THAT(text, Catch::Contains("\\xC3"));
}

TEST_CASE("YAML nested past yaml-cpp's guard gives a depth error, not \"bad file\"", "[task][messages][yaml]") {
  TaskCopy copy(kSource / "tasks/tea_preparation", "yaml_deep_block");
  std::string text = "name: tea\n";
  for (int i = 0; i < 600; ++i) text.append(static_cast<std::size_t>(2 * i), ' ').append("k").append(std::to_string(i)).append(":\n");
  text.append(1200, ' ').append("leaf\n");
  copy.write("task_profile.yaml", text);
  const std::vector<Diagnostic> diagnostics = diagnostics_of(copy.dir());
  REQUIRE(diagnostics.size() == 1);
  CHECK_THAT(diagnostics[0].message, Catch::Contains("found nesting deeper than 64 levels"));
  CHECK_THAT(diagnostics[0].message, !Catch::Contains("bad file"));
  CHECK_THAT(diagnostics[0].file, Catch::EndsWith("task_profile.yaml"));

  // Block nesting between the converter's limit and yaml-cpp's: the same message.
  std::string medium = "name: tea\n";
  for (int i = 0; i < 100; ++i) medium.append(static_cast<std::size_t>(2 * i), ' ').append("k").append(std::to_string(i)).append(":\n");
  medium.append(200, ' ').append("leaf\n");
  copy.write("task_profile.yaml", medium);
  const std::vector<Diagnostic> medium_diagnostics = diagnostics_of(copy.dir());
  REQUIRE_FALSE(medium_diagnostics.empty());
  CHECK_THAT(medium_diagnostics[0].message, Catch::Contains("deeper than 64 levels"));
}

TEST_CASE("a task_dag.json that is not an object does not cascade into other files", "[task][messages]") {
  for (const std::string root : {"[]", "[{\"id\": \"add_resin\"}]", "\"hand_layup\"", "42"}) {
    INFO(root);
    TaskCopy copy(kSource / "tasks/hand_layup", "dag_root_type");
    copy.write("task_dag.json", root);
    const std::vector<Diagnostic> diagnostics = diagnostics_of(copy.dir());
    REQUIRE(diagnostics.size() == 1);
    CHECK_THAT(diagnostics[0].file, Catch::EndsWith("task_dag.json"));
    CHECK_THAT(diagnostics[0].message, Catch::Contains("expected object"));
  }
  // The same for the other files: each wrong root is its own one error.
  TaskCopy copy(kSource / "tasks/hand_layup", "skills_root_type");
  copy.write("robot_skills.json", "[]");
  copy.write("state_schema.json", "null");
  const std::vector<Diagnostic> diagnostics = diagnostics_of(copy.dir());
  CHECK(diagnostics.size() == 2);
  for (const Diagnostic& d : diagnostics) {
    INFO(d.to_string());
    CHECK((d.file.ends_with("robot_skills.json") || d.file.ends_with("state_schema.json")));
  }
}
