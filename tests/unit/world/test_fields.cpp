// Values, the field table and its type checks: every rejection class of a single write.
#include <catch2/catch.hpp>

#include <limits>

#include "aura/world/digest.hpp"
#include "aura/world/field_table.hpp"
#include "hand_layup_fixture.hpp"

using namespace aura::world;
using aura::world::testing::hand_layup_spec;
using nlohmann::json;

TEST_CASE("Value: unknown is a value with a JSON spelling", "[world][value]") {
  Value unknown;
  CHECK(unknown.is_unknown());
  CHECK(unknown == Value::unknown());
  CHECK(unknown.to_json() == "unknown");
  CHECK(Value::integer(2) != Value::number(2.0));
  CHECK(Value::integer(2).numeric() == 2.0);
  CHECK(Value::number(0.5).to_string() == "0.5");
  CHECK(Value::boolean(true).to_json() == true);
  CHECK(Value::string("workplace").to_string() == "workplace");
}

TEST_CASE("FNV-1a 64 matches its published test vectors", "[world][digest]") {
  CHECK(fnv1a64("") == 0xcbf29ce484222325ULL);
  CHECK(fnv1a64("a") == 0xaf63dc4c8601ec8cULL);
  CHECK(fnv1a64("foobar") == 0x85944171f73967e8ULL);
  CHECK(digest_hex(0xaf63dc4c8601ec8cULL) == "af63dc4c8601ec8c");
  CHECK(digest_hex(1) == "0000000000000001");
}

TEST_CASE("FieldTable: paths, sorted ids and sections", "[world][fields]") {
  FieldTable table(hand_layup_spec());
  for (FieldId id = 1; id < table.size(); ++id) CHECK(table[id - 1].path < table[id].path);

  auto location = table.find("resin_bottle.location");
  REQUIRE(location);
  CHECK(table[*location].section == Section::object);
  CHECK(table[*location].entity == "resin_bottle");
  CHECK(table.find(Section::object, "resin_bottle", "location") == location);
  CHECK(table.find("steps.add_resin"));
  CHECK(table[*table.find("steps.add_resin")].reducer == Reducer::advance);
  CHECK(table.find("robot.status"));
  CHECK(table.find("resin_added"));
  CHECK_FALSE(table.find("resin_bottle.colour"));
  CHECK_FALSE(table.find("steps.nope"));
  CHECK(table.is_region("workplace"));
  CHECK(table.is_agent("human"));
  CHECK(table.is_object("roller"));
  CHECK_FALSE(table.is_object("workplace"));
  CHECK(table.robot_id() == "robot");
}

TEST_CASE("FieldTable: the robot is addressed as robot.* whatever its id", "[world][fields]") {
  WorldSpec spec = hand_layup_spec();
  spec.agents[1].id = "ur5";
  for (auto& object : spec.objects) {
    for (auto& attribute : object.attributes) {
      if (attribute.name == "held_by") attribute = attribute_from_json("held_by", "none", {"human", "ur5"});
    }
  }
  FieldTable table(spec);
  REQUIRE(table.robot_id() == "ur5");
  CHECK(table.find("robot.status") == table.find("ur5.status"));
  CHECK(table.find(Section::agent, "robot", "status") == table.find("ur5.status"));
}

TEST_CASE("FieldTable: coerce accepts typed values and unknown", "[world][fields]") {
  FieldTable table(hand_layup_spec());
  auto id = [&](const char* path) { return *table.find(path); };
  CHECK(*table.coerce(id("resin_added"), true).value == Value::boolean(true));
  CHECK(table.coerce(id("resin_added"), "unknown").value->is_unknown());
  CHECK(*table.coerce(id("layers_placed"), 3).value == Value::integer(3));
  CHECK(*table.coerce(id("layers_placed"), 2.0).value == Value::integer(2));
  CHECK(*table.coerce(id("predicted_next_action_confidence"), 1).value == Value::number(1.0));
  CHECK(*table.coerce(id("resin_bottle.location"), "workplace").value == Value::string("workplace"));
  CHECK(*table.coerce(id("resin_bottle.location"), "human").value == Value::string("human"));
  CHECK(*table.coerce(id("resin_bottle.held_by"), "robot").value == Value::string("robot"));
  CHECK(*table.coerce(id("current_action"), "pour resin").value == Value::string("pour resin"));
}

TEST_CASE("FieldTable: coerce refuses with the reason class", "[world][fields]") {
  FieldTable table(hand_layup_spec());
  auto refused = [&](const char* path, const json& value) {
    Coerced out = table.coerce(*table.find(path), value);
    REQUIRE_FALSE(out.value);
    return out;
  };
  Coerced yes = refused("resin_added", "yes");
  CHECK(yes.reason == RejectReason::type_mismatch);
  CHECK(yes.message.find("\"yes\"") != std::string::npos);
  CHECK(yes.message.find("boolean") != std::string::npos);
  CHECK(refused("resin_added", nullptr).reason == RejectReason::type_mismatch);
  CHECK(refused("layers_placed", 2.5).reason == RejectReason::type_mismatch);
  CHECK(refused("layers_placed", "3").reason == RejectReason::type_mismatch);
  CHECK(refused("layers_placed", 5).reason == RejectReason::out_of_bounds);
  CHECK(refused("layers_placed", -1).reason == RejectReason::out_of_bounds);
  CHECK(refused("predicted_next_action_confidence", 1.5).reason == RejectReason::out_of_bounds);
  Coerced phase = refused("current_phase", "lay_up");
  CHECK(phase.reason == RejectReason::enum_value);
  CHECK(phase.message.find("layup") != std::string::npos);
  CHECK(refused("resin_bottle.location", "kitchen").reason == RejectReason::enum_value);
  CHECK(refused("steps.mix", "done").reason == RejectReason::enum_value);
  CHECK(refused("robot.status", "sleeping").reason == RejectReason::enum_value);
  CHECK(refused("current_action", 3).reason == RejectReason::type_mismatch);
  CHECK(refused("resin_bottle.held_by", "nobody").reason == RejectReason::enum_value);
  CHECK(refused("weigh_scale.reading_g", std::numeric_limits<double>::infinity()).reason ==
        RejectReason::out_of_bounds);
}

TEST_CASE("FieldTable: an inconsistent spec is refused", "[world][fields]") {
  WorldSpec duplicate = hand_layup_spec();
  duplicate.objects.push_back(duplicate.objects.front());
  CHECK_THROWS_AS(FieldTable(duplicate), std::invalid_argument);

  WorldSpec bad_initial = hand_layup_spec();
  bad_initial.variables[2].initial = Value::integer(9);  // layers_placed within [0, 4]
  CHECK_THROWS_WITH(FieldTable(bad_initial), Catch::Contains("layers_placed"));

  WorldSpec bad_location = hand_layup_spec();
  bad_location.objects[0].location = "kitchen";
  CHECK_THROWS_WITH(FieldTable(bad_location), Catch::Contains("resin_bottle.location"));

  CHECK_THROWS_AS(attribute_from_json("size", json::array(), {}), std::invalid_argument);
}
