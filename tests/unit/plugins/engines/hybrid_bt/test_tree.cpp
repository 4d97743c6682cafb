// The compiled tree: its shape per mode, its text and DOT forms, and the config checks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>
#include <string>

#include "auraplug/hybrid_bt/config.hpp"
#include "aura/json/diagnostic.hpp"
#include "engine_support.hpp"

using aura::hybrid_bt::Mode;
using json = nlohmann::json;

namespace {

std::size_t line_count(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

std::string first_message(const aura::DiagnosticError& error) { return error.diagnostics().at(0).to_string(); }

}  // namespace

TEST_CASE("the hand-layup tree has one leaf per rule and per dispatchable skill", "[engine][tree]") {
  const auto tree = engine_test::tree(Mode::hybrid);
  CHECK(tree.safety.size() == 2);
  CHECK(tree.reactive.size() == 4);
  CHECK(tree.skills.size() == 5);
  REQUIRE(tree.dispatch.size() == 4);  // hand_over_roller has no trigger steps: request only
  CHECK(tree.skills[tree.dispatch[0]].skill->id == "move_resin_to_workplace");
  CHECK(tree.skills[tree.dispatch[3]].skill->id == "consolidate_with_roller_force");
  CHECK(tree.skills[tree.dispatch[3]].touched_objects == std::vector<std::string>{"roller"});
  CHECK(tree.intent_confidence_field == "predicted_next_action_confidence");
  CHECK(tree.confidence_threshold == 0.5);
  CHECK(tree.has_timers);
  CHECK(tree.reactive[1].keywords == std::vector<std::string>{"roller", "rolling tool"});
}

TEST_CASE("tree text lists every node in priority order", "[engine][tree]") {
  const auto tree = engine_test::tree(Mode::hybrid);
  const std::string text = aura::hybrid_bt::tree_to_text(tree);
  CHECK(line_count(text) == tree.node_count());
  const auto at = [&](const std::string& s) { return text.find(s); };
  REQUIRE(at("1 safety") != std::string::npos);
  CHECK(at("1 safety") < at("2 reactive"));
  CHECK(at("2 reactive") < at("3 dispatch"));
  CHECK(at("3 dispatch") < at("4 fallback:llm"));
  CHECK(at("4 fallback:llm") < at("5 idle"));
  CHECK(at("safety:ppe  [when ppe_compliant == false → ABORT \"Operator without gloves or glasses: robot stopped.\"]") != std::string::npos);
  CHECK(at("auto:move_resin_to_workplace  [trigger place_cup_on_scale completed; resin_bottle.location == storage_area and resin_added == false") != std::string::npos);
  CHECK(at("reactive:mix_reminder  [timer every 60 s when steps.mix_resin == in_progress → SPEAK") != std::string::npos);
  CHECK(at("predicted_next_action_confidence < 0.5") != std::string::npos);

  const std::string bt = aura::hybrid_bt::tree_to_text(engine_test::tree(Mode::bt_only));
  CHECK(bt.find("4 fallback:ask_human") != std::string::npos);
  CHECK(bt.find("fallback:llm") == std::string::npos);

  const auto llm_tree = engine_test::tree(Mode::llm_only);
  const std::string llm = aura::hybrid_bt::tree_to_text(llm_tree);
  CHECK(line_count(llm) == llm_tree.node_count());
  CHECK(llm.find("2 model") != std::string::npos);
  CHECK(llm.find("dispatch") == std::string::npos);
}

TEST_CASE("tree DOT has a node per tree node and an edge per parent link", "[engine][tree]") {
  const auto tree = engine_test::tree(Mode::hybrid);
  const std::string dot = aura::hybrid_bt::tree_to_dot(tree);
  CHECK(dot.rfind("digraph hybrid_bt {", 0) == 0);
  std::size_t nodes = 0, edges = 0;
  std::istringstream lines(dot);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(" -> ") != std::string::npos) ++edges;
    else if (line.find("[shape=") != std::string::npos) ++nodes;
  }
  CHECK(nodes == tree.node_count());
  CHECK(edges == tree.node_count() - 1);
  CHECK(dot.find("\"dispatch\" -> \"auto_move_resin_to_workplace\";") != std::string::npos);
  CHECK(dot.find("\"root\" -> \"idle\";") != std::string::npos);
  CHECK(dot.find("\\\"Do you need help?\\\"") != std::string::npos);  // quotes escaped
}

TEST_CASE("compile_task_tree takes the mode from workflow_config", "[engine][tree]") {
  const auto tree = aura::hybrid_bt::compile_task_tree(engine_test::hand_layup());
  CHECK(tree.config.mode == Mode::hybrid);
  // root, safety + 2, reactive + 4 rules + the action_mapping leaf, dispatch + 4, fallback, idle
  CHECK(tree.node_count() == 2 + 2 + 1 + 4 + 1 + 1 + 4 + 1 + 1);
}

TEST_CASE("the nodes a tick visits follow from the tree and where it stopped", "[engine][tree]") {
  using aura::hybrid_bt::Branch;
  const auto tree = engine_test::tree(Mode::hybrid);  // 2 safety, 4 + 1 (action_mapping) reactive, 4 dispatch leaves
  CHECK(tree.nodes_visited({Branch::safety, 0, true}) == 3);  // root, safety, its first leaf
  CHECK(tree.nodes_visited({Branch::reactive, 1, true}) == 2 + 2 + 1 + 2);
  CHECK(tree.nodes_visited({Branch::reactive, 4, true}) == 2 + 2 + 1 + 5);  // the action_mapping leaf
  CHECK(tree.nodes_visited({Branch::dispatch, 0, true}) == 2 + 2 + 1 + 5 + 1 + 4);
  CHECK(tree.nodes_visited({Branch::fallback, 0, true}) == tree.node_count() - 1);
  CHECK(tree.nodes_visited({Branch::idle, 0, true}) == tree.node_count());
  CHECK(tree.nodes_visited({Branch::idle, 0, false}) == tree.node_count() - 4);  // robot busy: no dispatch leaf
  const auto llm = engine_test::tree(Mode::llm_only);
  CHECK(llm.nodes_visited({Branch::safety, 1, true}) == 4);
  CHECK(llm.nodes_visited({Branch::model, 0, true}) == llm.node_count());
}

TEST_CASE("config errors name the pointer and what was expected", "[engine][config]") {
  using aura::hybrid_bt::parse_engine_config;
  CHECK(parse_engine_config(json::object(), "c").mode == Mode::hybrid);
  CHECK(parse_engine_config({{"mode", "bt-only"}, {"x-note", 1}}, "c").mode == Mode::bt_only);
  const auto full = parse_engine_config({{"mode", "llm-only"}, {"model_endpoint", "cloud"}, {"max_attempts", 3},
                                         {"intent", {{"source", "vlm"}, {"fallback_on_low_confidence", false}}},
                                         {"active_work", {{"condition", "layers_placed > 0"}, {"held_objects", false}}}},
                                        "c");
  CHECK(full.model_endpoint == "cloud");
  CHECK(full.max_attempts == 3);
  CHECK(full.intent_source == "vlm");
  CHECK_FALSE(full.fallback_on_low_confidence);
  CHECK(full.active_work_condition == "layers_placed > 0");
  CHECK_FALSE(full.held_objects_block);

  try {
    parse_engine_config({{"mode", "fast"}}, "profile.json");
    FAIL("no error");
  } catch (const aura::DiagnosticError& error) {
    CHECK(error.diagnostics().at(0).pointer == "/mode");
    CHECK(first_message(error).find("profile.json") != std::string::npos);
  }
  CHECK_THROWS_AS(parse_engine_config({{"max_attempts", 0}}, "c"), aura::DiagnosticError);
  CHECK_THROWS_AS(parse_engine_config({{"colour", "red"}}, "c"), aura::DiagnosticError);
  CHECK_THROWS_AS(parse_engine_config(json::array(), "c"), aura::DiagnosticError);
}

TEST_CASE("config that does not fit the task is refused at compile time", "[engine][config]") {
  try {
    engine_test::tree(Mode::hybrid, {{"active_work", {{"condition", "glue_level > 3"}}}});
    FAIL("no error");
  } catch (const aura::DiagnosticError& error) {
    CHECK(error.diagnostics().at(0).pointer == "/active_work/condition");
    CHECK(first_message(error).find("glue_level") != std::string::npos);
  }
  try {
    engine_test::tree(Mode::hybrid, {{"active_work", {{"condition", "resin_added == == true"}}}});
    FAIL("no error");
  } catch (const aura::DiagnosticError& error) {
    CHECK(error.diagnostics().at(0).message.rfind("column ", 0) == 0);
  }
  try {
    engine_test::tree(Mode::hybrid, {{"intent", {{"confidence_field", "current_action"}}}});
    FAIL("no error");
  } catch (const aura::DiagnosticError& error) {
    CHECK(error.diagnostics().at(0).pointer == "/intent/confidence_field");
  }
}
