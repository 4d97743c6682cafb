// The corpus of broken task variants (tests/fixtures/broken_tasks/cases.json): every one
// mistake yields its expected diagnostic naming the right file and JSON pointer, and many
// mistakes at once are all reported in a single run. Cases of the "check" stage (program
// text) load without a diagnostic here: aura-host --check finds them.
#include <catch2/catch.hpp>

#include <set>

#include "aura/task/loader.hpp"
#include "task_fixture.hpp"

using aura::Diagnostic;
using nlohmann::json;

namespace {

const std::filesystem::path kSource(AURA_SOURCE_DIR);
const std::filesystem::path kFixtures = kSource / "tests/fixtures/broken_tasks";

json manifest() {
  std::ifstream in(kFixtures / "cases.json");
  return json::parse(in);
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void apply_variant(const TaskCopy& copy, const json& broken) {
  if (auto it = broken.find("patch"); it != broken.end())
    for (const auto& [file, operations] : it->items()) copy.patch(file, operations);
  if (auto it = broken.find("overlay"); it != broken.end()) copy.overlay(kFixtures / it->get<std::string>());
  if (auto it = broken.find("delete"); it != broken.end())
    for (const auto& file : *it) copy.remove(file.get<std::string>());
}

std::vector<Diagnostic> diagnostics_of(const std::filesystem::path& dir) {
  try {
    aura::task::load_task(dir);
  } catch (const aura::DiagnosticError& e) {
    return e.diagnostics();
  }
  return {};
}

bool matches(const Diagnostic& d, const json& expect) {
  if (!ends_with(d.file, expect.at("file").get<std::string>())) return false;
  if (d.pointer != expect.at("pointer").get<std::string>()) return false;
  if (expect.contains("line") && d.line != expect.at("line").get<int>()) return false;
  return d.message.find(expect.at("message").get<std::string>()) != std::string::npos;
}

std::string listing(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) out += "  " + d.to_string() + "\n";
  return out.empty() ? "  (no diagnostics: the task loaded)\n" : out;
}

}  // namespace

TEST_CASE("the broken-task corpus has at least 30 distinct one-mistake variants", "[task][broken]") {
  const json cases = manifest().at("cases");
  CHECK(cases.size() >= 30);
  std::set<std::string> names;
  for (const json& broken : cases) CHECK(names.insert(broken.at("name").get<std::string>()).second);
}

TEST_CASE("every broken variant yields its expected diagnostic", "[task][broken]") {
  const json cases = manifest().at("cases");
  for (const json& broken : cases) {
    const std::string name = broken.at("name").get<std::string>();
    INFO("case " << name);
    TaskCopy copy(kSource / "tasks" / broken.at("base").get<std::string>(), name);
    apply_variant(copy, broken);
    const std::vector<Diagnostic> diagnostics = diagnostics_of(copy.dir());
    if (broken.value("stage", "load") == "check") {
      // Program text is the .prog parser's business, in aura-host --check
      // (tests/unit/runtime/test_task_check.cpp); the loader has no scanner of its own.
      INFO("case " << name << ": the loader reported\n" << listing(diagnostics));
      CHECK(diagnostics.empty());
      continue;
    }
    const json& expect = broken.at("expect");
    bool found = false;
    for (const Diagnostic& d : diagnostics) found = found || matches(d, expect);
    INFO("case " << name << ": expected " << expect.dump() << "\ngot:\n" << listing(diagnostics));
    CHECK(found);
    // every diagnostic names a file of the copy and says what was expected or allowed
    for (const Diagnostic& d : diagnostics) {
      CHECK(d.file.rfind(copy.dir().string(), 0) == 0);
      const bool says_what = d.message.find("expected") != std::string::npos ||
                             d.message.find("allowed:") != std::string::npos ||
                             d.message.find("missing") != std::string::npos;
      CHECK(says_what);
    }
  }
}

TEST_CASE("several mistakes in several files are all reported in one run", "[task][broken]") {
  const json cases = manifest().at("cases");
  const std::vector<std::string> chosen = {"dag_unknown_phase", "state_default_wrong_type", "scene_unknown_location",
                                           "skill_precondition_syntax_error", "skill_unknown_executor",
                                           "profile_action_mapping_unknown_skill", "positions_non_unit_quaternion"};
  TaskCopy copy(kSource / "tasks/hand_layup", "several");
  std::vector<json> expected;
  for (const json& broken : cases)
    if (std::find(chosen.begin(), chosen.end(), broken.at("name").get<std::string>()) != chosen.end()) {
      apply_variant(copy, broken);
      expected.push_back(broken.at("expect"));
    }
  REQUIRE(expected.size() == chosen.size());
  const std::vector<Diagnostic> diagnostics = diagnostics_of(copy.dir());
  INFO(listing(diagnostics));
  for (const json& expect : expected) {
    bool found = false;
    for (const Diagnostic& d : diagnostics) found = found || matches(d, expect);
    INFO("expected " << expect.dump());
    CHECK(found);
  }
}

TEST_CASE("diagnostics render as file: pointer: message and YAML ones with line:column", "[task][broken]") {
  TaskCopy copy(kSource / "tasks/tea_preparation", "render");
  copy.overlay(kFixtures / "yaml_misspelt_field");
  const auto diagnostics = diagnostics_of(copy.dir());
  REQUIRE_FALSE(diagnostics.empty());
  bool rendered = false;
  for (const Diagnostic& d : diagnostics)
    rendered = rendered || d.to_string() == (copy.dir() / "task_profile.yaml").string() +
                                                ":9:5: /safety_rules/0/conditon: unknown field \"conditon\" "
                                                "(allowed: condition, decision, id, message, names matching \"^x-\")";
  INFO(listing(diagnostics));
  CHECK(rendered);
}

TEST_CASE("a directory that is not a task is one clear error", "[task][broken]") {
  const auto missing = diagnostics_of(kSource / "tests/fixtures/broken_tasks/does_not_exist");
  REQUIRE(missing.size() == 1);
  CHECK(missing[0].message.find("no task directory") != std::string::npos);
  TaskCopy empty(kFixtures / "two_profiles", "empty");
  empty.remove("task_profile.yaml");
  const auto all_missing = diagnostics_of(empty.dir());
  CHECK(all_missing.size() == 6);  // every file is missing, each reported
}

TEST_CASE("a 2,000,000-character expression is not echoed whole", "[task][broken]") {
  TaskCopy copy(kSource / "tasks/hand_layup", "huge_expression");
  json profile = copy.read_json("task_profile.json");
  std::string condition(2'000'000, 'x');
  condition += " ==";
  profile["safety_rules"][0]["condition"] = condition;
  copy.write_json("task_profile.json", profile);
  const std::vector<Diagnostic> diagnostics = diagnostics_of(copy.dir());
  REQUIRE_FALSE(diagnostics.empty());
  for (const Diagnostic& d : diagnostics) CHECK(d.message.size() < 1040);
  bool said = false;
  for (const Diagnostic& d : diagnostics) said = said || d.message.find("characters in all)") != std::string::npos;
  CHECK(said);
}
