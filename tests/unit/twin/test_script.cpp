// twin.json: the shipped script loads; each kind of mistake is reported with its pointer.
#include <catch2/catch.hpp>

#include <fstream>

#include "temp_dir.hpp"
#include "twin_fixture.hpp"

using aura::twin::parse_script;

namespace {

std::vector<std::string> problems(const nlohmann::json& doc) {
  try {
    parse_script(doc, "twin.json", aura::test::hand_layup());
  } catch (const aura::DiagnosticError& e) {
    std::vector<std::string> out;
    for (const auto& d : e.diagnostics()) out.push_back(d.to_string());
    return out;
  }
  return {};
}

bool mentions(const std::vector<std::string>& list, const std::string& text) {
  for (const auto& s : list)
    if (s.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("the shipped hand-layup script loads with every DAG step scripted") {
  const auto& script = aura::test::hand_layup_script();
  CHECK(script.work_region == "workplace");
  CHECK(script.steps.size() == aura::test::hand_layup().dag.nodes.size() - 1);
  CHECK(script.interventions.size() == 4);
  CHECK(script.step("consolidate_laminate")->by_skill == std::optional<std::string>("consolidate_with_roller_force"));
  CHECK(script.step("add_resin")->needs == std::vector<std::string>{"resin_bottle"});
}

TEST_CASE("schema violations name the pointer and what was expected") {
  auto doc = aura::test::hand_layup_script_json();
  doc["render"]["fps"] = "fast";
  doc["steps"]["add_resin"]["duration_s"] = -1;
  doc["bogus"] = 1;
  const auto p = problems(doc);
  CHECK(mentions(p, "twin.json: /render/fps"));
  CHECK(mentions(p, "/steps/add_resin/duration_s"));
  CHECK(mentions(p, "bogus"));
}

TEST_CASE("references the task does not have are refused, every one in one pass") {
  auto doc = aura::test::hand_layup_script_json();
  doc["steps"]["add_resin"]["needs"] = {"glue_pot"};
  doc["steps"].erase("mix_resin");
  doc["steps"]["weigh_mixture"]["state"] = {{"mixture_weighed", "yes"}, {"no_such_var", 1}};
  doc["interventions"][0]["skill"] = "teleport";
  doc["objects"].erase("mold");
  doc["steps"]["place_sheet_1"]["jitter_s"] = 100;
  const auto p = problems(doc);
  CHECK(mentions(p, "/steps/add_resin/needs/0: found \"glue_pot\", expected an object of initial_scene.json"));
  CHECK(mentions(p, "has no \"mix_resin\", expected every DAG step but the start"));
  CHECK(mentions(p, "/steps/weigh_mixture/state/mixture_weighed: found \"yes\", expected a boolean"));
  CHECK(mentions(p, "/steps/weigh_mixture/state/no_such_var"));
  CHECK(mentions(p, "/interventions/0/skill: found \"teleport\""));
  CHECK(mentions(p, "has no \"mold\", expected every object of initial_scene.json to be drawn"));
  CHECK(mentions(p, "/steps/place_sheet_1/jitter_s"));
}

TEST_CASE("a missing or malformed file names the file") {
  std::vector<aura::Diagnostic> d;
  try {
    aura::twin::load_script(aura::test::hand_layup(), std::filesystem::path("/nonexistent/twin.json"));
  } catch (const aura::DiagnosticError& e) {
    d = e.diagnostics();
  }
  REQUIRE(d.size() == 1);
  CHECK(d[0].file == "/nonexistent/twin.json");
}

TEST_CASE("text that is not JSON, or overflows a double, is a diagnostic, not a crash") {
  aura::test::TempDir dir;
  for (const std::string text : {"{\"seed\": ", "{\"render\": {\"fps\": 1e999}}"}) {
    const auto file = dir.path() / "twin.json";
    std::ofstream(file) << text;
    std::vector<aura::Diagnostic> d;
    try {
      aura::twin::load_script(aura::test::hand_layup(), file);
    } catch (const aura::DiagnosticError& e) {
      d = e.diagnostics();
    }
    REQUIRE(d.size() == 1);
    CHECK(d[0].file == file.string());
    CHECK(d[0].line == 1);
  }
}

TEST_CASE("step attributes must be declared by their object in initial_scene.json, with its type") {
  auto doc = aura::test::tea_script_json();
  const auto& tea = aura::test::tea_preparation();
  REQUIRE_NOTHROW(parse_script(doc, "twin.json", tea));
  doc["steps"]["fill_kettle"]["attributes"] = {{"kettle", {{"filled", "yes"}, {"colour", "red"}}}, {"teapot", {{"lid", "open"}}}};
  std::vector<std::string> p;
  try {
    parse_script(doc, "twin.json", tea);
  } catch (const aura::DiagnosticError& e) {
    for (const auto& d : e.diagnostics()) p.push_back(d.to_string());
  }
  CHECK(mentions(p, "/steps/fill_kettle/attributes/kettle/filled: found \"yes\", expected a boolean"));
  CHECK(mentions(p, "/steps/fill_kettle/attributes/kettle/colour: found \"colour\", expected an attribute of \"kettle\" "
                    "in initial_scene.json (filled, lid, power)"));
  CHECK(mentions(p, "/steps/fill_kettle/attributes/teapot: found \"teapot\", expected an object of initial_scene.json"));
}

TEST_CASE("done_when names objects with a slot in their region and excludes by_skill") {
  auto doc = aura::test::hand_layup_script_json();
  doc["steps"]["add_resin"]["done_when"] = {{"resin_bottle", "nowhere"}, {"ghost", "workplace"}};
  doc["steps"]["consolidate_laminate"]["done_when"] = {{"roller", "workplace"}};
  doc["steps"]["add_hardener"]["done_when"] = nlohmann::json::object();
  const auto p = problems(doc);
  CHECK(mentions(p, "/steps/add_resin/done_when/resin_bottle: found \"nowhere\", expected a region"));
  CHECK(mentions(p, "/steps/add_resin/done_when/ghost: found \"ghost\", expected an object"));
  CHECK(mentions(p, "/steps/consolidate_laminate/done_when: is given with by_skill"));
  CHECK(mentions(p, "/steps/add_hardener/done_when: is empty"));
}
