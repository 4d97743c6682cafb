// parse_patch: sections, typed writes, and each rejection class with its pointer.
#include <catch2/catch.hpp>

#include "aura/world/evidence.hpp"
#include "hand_layup_fixture.hpp"

using namespace aura::world;
using aura::world::testing::hand_layup_spec;
using nlohmann::json;

namespace {

const FieldTable& table() {
  static const FieldTable fields(hand_layup_spec());
  return fields;
}

ParsedPatch parse(const json& patch) { return parse_patch(table(), patch); }

Rejection only_rejection(const ParsedPatch& parsed) {
  REQUIRE(parsed.rejections.size() == 1);
  return parsed.rejections.front();
}

}  // namespace

TEST_CASE("parse_patch: the example patch of the issue", "[world][evidence]") {
  ParsedPatch parsed = parse(json::parse(R"({
    "state": {"resin_added": true, "layers_placed": 1},
    "objects": {"resin_bottle": {"location": "workplace"}},
    "steps": {"add_resin": "completed"},
    "events": [{"type": "utterance", "text": "resin is in"}],
    "confidence": 0.8, "t": 3.5})"));
  REQUIRE(parsed.ok());
  REQUIRE(parsed.writes.size() == 4);
  CHECK(table()[parsed.writes[0].field].path == "resin_bottle.location");
  CHECK(parsed.writes[0].value == Value::string("workplace"));
  CHECK(table()[parsed.writes[1].field].path == "layers_placed");
  CHECK(table()[parsed.writes[2].field].path == "resin_added");
  CHECK(table()[parsed.writes[3].field].path == "steps.add_resin");
  REQUIRE(parsed.events.size() == 1);
  CHECK(parsed.events[0]["text"] == "resin is in");
  CHECK(*parsed.confidence == 0.8);
  CHECK(*parsed.t == 3.5);
  CHECK_FALSE(parsed.partial);
}

TEST_CASE("parse_patch: agents, the robot shorthand and unknown values", "[world][evidence]") {
  ParsedPatch parsed = parse({{"agents", {{"robot", {{"status", "busy"}}}}},
                              {"robot", {{"status", "idle"}}},
                              {"objects", {{"brush_2", {{"location", "unknown"}}}}}});
  REQUIRE(parsed.ok());
  REQUIRE(parsed.writes.size() == 3);
  CHECK(parsed.writes[0].value == Value::string("busy"));
  CHECK(parsed.writes[2].value == Value::string("idle"));
  CHECK(parsed.writes[1].value.is_unknown());
}

TEST_CASE("parse_patch: a boolean set to \"yes\" is a type mismatch", "[world][evidence]") {
  const Rejection r = only_rejection(parse({{"state", {{"resin_added", "yes"}}}}));
  CHECK(r.reason == RejectReason::type_mismatch);
  CHECK(r.pointer == "/state/resin_added");
  CHECK(r.to_string().find("resin_added") != std::string::npos);
}

TEST_CASE("parse_patch: unknown names are refused", "[world][evidence]") {
  CHECK(only_rejection(parse({{"objects", {{"glue_gun", {{"location", "workplace"}}}}}})).reason ==
        RejectReason::unknown_name);
  const Rejection attribute = only_rejection(parse({{"objects", {{"resin_bottle", {{"colour", "red"}}}}}}));
  CHECK(attribute.reason == RejectReason::unknown_name);
  CHECK(attribute.pointer == "/objects/resin_bottle/colour");
  CHECK(only_rejection(parse({{"state", {{"resin_add", true}}}})).reason == RejectReason::unknown_name);
  CHECK(only_rejection(parse({{"steps", {{"add_glue", "completed"}}}})).reason == RejectReason::unknown_name);
  CHECK(only_rejection(parse({{"agents", {{"dog", {{"status", "idle"}}}}}})).reason == RejectReason::unknown_name);
}

TEST_CASE("parse_patch: a typo in a section name never passes silently", "[world][evidence]") {
  const Rejection r = only_rejection(parse({{"sate", {{"resin_added", true}}}}));
  CHECK(r.reason == RejectReason::unknown_name);
  CHECK(r.pointer == "/sate");
  CHECK(r.message.find("did you mean \"state\"") != std::string::npos);
  CHECK(r.message.find("extensions") != std::string::npos);
  CHECK(only_rejection(parse({{"operator", {{"heart_rate", 80}}}})).reason == RejectReason::unknown_name);
}

TEST_CASE("parse_patch: enum values and bounds", "[world][evidence]") {
  CHECK(only_rejection(parse({{"state", {{"current_phase", "lay_up"}}}})).reason == RejectReason::enum_value);
  CHECK(only_rejection(parse({{"steps", {{"mix", "done"}}}})).reason == RejectReason::enum_value);
  CHECK(only_rejection(parse({{"state", {{"layers_placed", 7}}}})).reason == RejectReason::out_of_bounds);
  CHECK(only_rejection(parse({{"confidence", 1.2}})).reason == RejectReason::out_of_bounds);
}

TEST_CASE("parse_patch: read-only fields and malformed shapes", "[world][evidence]") {
  CHECK(only_rejection(parse({{"objects", {{"resin_bottle", {{"class", "jar"}}}}}})).reason == RejectReason::read_only);
  CHECK(only_rejection(parse({{"agents", {{"human", {{"kind", "robot"}}}}}})).reason == RejectReason::read_only);
  CHECK(only_rejection(parse(json::array())).reason == RejectReason::malformed);
  CHECK(only_rejection(parse({{"state", json::array({1, 2})}})).reason == RejectReason::malformed);
  CHECK(only_rejection(parse({{"events", {{"type", "x"}}}})).reason == RejectReason::malformed);
  CHECK(only_rejection(parse({{"events", json::array({json::object()})}})).reason == RejectReason::malformed);
  CHECK(only_rejection(parse({{"extensions", {{"operator", 5}}}})).reason == RejectReason::malformed);
  CHECK(only_rejection(parse({{"partial", "yes"}})).reason == RejectReason::type_mismatch);
  CHECK(only_rejection(parse_patch_text(table(), "{\"state\": ")).reason == RejectReason::malformed);
}

TEST_CASE("parse_patch: every problem of a patch is reported", "[world][evidence]") {
  ParsedPatch parsed = parse({{"state", {{"resin_added", "yes"}, {"layers_placed", 9}, {"mixture_mixed", true}}},
                              {"objects", {{"nothing", json::object()}}}});
  CHECK(parsed.rejections.size() == 3);
  CHECK(parsed.writes.size() == 1);  // mixture_mixed; the model decides whether it applies
}

TEST_CASE("parse_patch: relations and extensions", "[world][evidence]") {
  ParsedPatch parsed = parse(json::parse(R"({
    "relations": {"add": [{"subject": "resin_bottle", "relation": "on", "object": "workplace"}],
                  "remove": [{"subject": "resin_bottle", "relation": "on", "object": "storage_area"}]},
    "extensions": {"operator": {"heart_rate": 82}},
    "x-gaze": {"target": "mold"}})"));
  REQUIRE(parsed.ok());
  REQUIRE(parsed.relations_added.size() == 1);
  CHECK(parsed.relations_added[0].object == "workplace");
  REQUIRE(parsed.relations_removed.size() == 1);
  REQUIRE(parsed.extensions.size() == 2);
  CHECK(parsed.extensions[0].first == "operator");
  CHECK(parsed.extensions[1].first == "x-gaze");

  CHECK(only_rejection(parse(json::parse(
                           R"({"relations": {"add": [{"subject": "resin_bottle", "relation": "over", "object": "mold"}]}})")))
            .reason == RejectReason::unknown_name);
  CHECK(parse(json::parse(R"({"relations": {"add": [{"subject": "ghost", "relation": "on", "object": "moon"}]}})"))
            .rejections.size() == 2);
  CHECK(parse(json::parse(R"({"relations": {"add": [{"subject": "mold", "relation": "x-touches", "object": "roller"}]}})"))
            .ok());
  CHECK(only_rejection(parse(json::parse(R"({"relations": {"add": [{"subject": "mold", "relation": "on"}]}})"))).reason ==
        RejectReason::malformed);
}

TEST_CASE("patch_from_assignments: flat paths to a patch", "[world][evidence]") {
  std::vector<std::string> unknown;
  json patch = patch_from_assignments(table(),
                                      {{"resin_bottle.location", "workplace"},
                                       {"resin_added", true},
                                       {"steps.mix", "completed"},
                                       {"robot.status", "idle"},
                                       {"nothing.here", 1}},
                                      &unknown);
  CHECK(patch == json::parse(R"({"objects": {"resin_bottle": {"location": "workplace"}},
                                  "state": {"resin_added": true}, "steps": {"mix": "completed"},
                                  "agents": {"robot": {"status": "idle"}}})"));
  CHECK(unknown == std::vector<std::string>{"nothing.here"});
  CHECK(parse(patch).ok());
}

TEST_CASE("patch_sections lists every section the parser accepts", "[world][evidence]") {
  for (const auto& section : patch_sections()) {
    json patch = {{section, json::object()}};
    ParsedPatch parsed = parse(patch);
    for (const auto& r : parsed.rejections) CHECK(r.reason != RejectReason::unknown_name);
  }
}
