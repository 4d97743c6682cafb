// PoseMapper: poses to locations (smallest containing region), stacking, only changes,
// malformed messages refused whole with the field named; config checked against the scene.
#include <catch2/catch.hpp>

#include "auraplug/sim_poses/pose_mapper.hpp"

using namespace aura::sim_poses;
using nlohmann::json;

namespace {

json task() {
  return {{"scene",
           {{"regions", {{{"id", "table"}}, {{"id", "red_zone"}}, {{"id", "basket"}}}},
            {"objects", {{{"id", "red_cuboid_1"}}, {{"id", "blue_cuboid_1"}}}}}}};
}

json config() {
  return json::parse(R"({
    "objects": ["red_cuboid_1", "blue_cuboid_1"],
    "regions": {"table": {"center_m": [0, 0], "size_m": [1.0, 1.0]},
                "red_zone": {"center_m": [0.3, 0.3], "size_m": [0.2, 0.2]},
                "basket": {"center_m": [2.0, 0], "size_m": [0.4, 0.4]}},
    "stacking": true})");
}

json poses(double rx, double ry, double rz, double bx, double by, double bz) {
  return {{"type", "object_poses"}, {"t", 1.5},
          {"poses", {{"red_cuboid_1", {{"position", {rx, ry, rz}}}}, {"blue_cuboid_1", {{"position", {bx, by, bz}}}}}}};
}

}  // namespace

TEST_CASE("sim_poses: the smallest region containing an object is its location", "[sim_poses]") {
  PoseMapper mapper(parse_config(config(), task()));
  const auto patch = mapper.update(poses(0.3, 0.3, 0.0, -0.2, 0.1, 0.0));
  REQUIRE(patch);
  CHECK((*patch)["objects"]["red_cuboid_1"]["location"] == "red_zone");  // inside table and red_zone
  CHECK((*patch)["objects"]["blue_cuboid_1"]["location"] == "table");
  CHECK((*patch)["t"] == 1.5);
}

TEST_CASE("sim_poses: only changes are emitted; outside every region keeps the last location", "[sim_poses]") {
  PoseMapper mapper(parse_config(config(), task()));
  REQUIRE(mapper.update(poses(0.3, 0.3, 0.0, -0.2, 0.1, 0.0)));
  CHECK_FALSE(mapper.update(poses(0.31, 0.29, 0.0, -0.21, 0.1, 0.0)));  // moved within the same regions
  const auto carried = mapper.update(poses(5.0, 5.0, 0.4, -0.2, 0.1, 0.0));  // in the gripper, nowhere
  CHECK_FALSE(carried);
  CHECK(mapper.locations().at("red_cuboid_1") == "red_zone");
  const auto dropped = mapper.update(poses(2.0, 0.1, 0.0, -0.2, 0.1, 0.0));
  REQUIRE(dropped);
  CHECK((*dropped)["objects"] == json({{"red_cuboid_1", {{"location", "basket"}}}}));
}

TEST_CASE("sim_poses: an object resting on another is on_top_of it", "[sim_poses]") {
  PoseMapper mapper(parse_config(config(), task()));
  auto first = mapper.update(poses(0.0, 0.0, 0.0, 0.2, 0.2, 0.0));
  REQUIRE(first);
  CHECK((*first)["objects"]["blue_cuboid_1"]["on_top_of"] == "none");
  auto stacked = mapper.update(poses(0.0, 0.0, 0.0, 0.01, -0.01, 0.05));
  REQUIRE(stacked);
  CHECK((*stacked)["objects"]["blue_cuboid_1"]["on_top_of"] == "red_cuboid_1");
  CHECK((*stacked)["objects"]["blue_cuboid_1"]["location"] == "table");
  CHECK_FALSE((*stacked)["objects"].contains("red_cuboid_1"));  // red is under, unchanged
}

TEST_CASE("sim_poses: a malformed message is refused whole, naming the field", "[sim_poses]") {
  PoseMapper mapper(parse_config(config(), task()));
  auto error_of = [&](const json& message) {
    try {
      (void)mapper.update(message);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of(json::array()) == "pose message: expected a JSON object");
  CHECK_THAT(error_of({{"poses", 3}}), Catch::Contains("/poses: missing or not an object"));
  CHECK_THAT(error_of({{"poses", {{"red_cuboid_1", {{"position", {1, 2}}}}}}}),
             Catch::Contains("/poses/red_cuboid_1/position: found [1,2], expected [x, y, z]"));
  json bad = poses(0.3, 0.3, 0.0, -0.2, 0.1, 0.0);
  bad["poses"]["blue_cuboid_1"]["position"][2] = "up";
  CHECK_THAT(error_of(bad), Catch::Contains("/poses/blue_cuboid_1/position/2: found \"up\""));
  CHECK(mapper.locations().empty());  // the valid red pose in that message was not applied
  // Objects the config does not name are a simulator's business, not an error.
  json extra = poses(0.3, 0.3, 0.0, -0.2, 0.1, 0.0);
  extra["poses"]["robot_base"] = {{"position", {0, 0, 0}}};
  CHECK(mapper.update(extra));
}

TEST_CASE("sim_poses: config names every object and region missing from the scene", "[sim_poses]") {
  json c = config();
  c["objects"].push_back("purple_cuboid");
  c["regions"]["shelf"] = {{"center_m", {0, 0}}, {"size_m", {1, 1}}};
  try {
    (void)parse_config(c, task());
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("/objects/2: \"purple_cuboid\" is not an object of initial_scene.json"));
    CHECK_THAT(e.what(), Catch::Contains("/regions/shelf: not a region of initial_scene.json"));
  }
}

namespace {

json kitchen() {
  return {{"scene",
           {{"regions", {{{"id", "counter"}}}},
            {"objects", {{{"id", "kettle"}, {"attributes", {{"lid", "closed"}, {"filled", false}, {"power", "off"}, {"litres", 0.0}}}},
                         {{"id", "cup"}, {"attributes", {{"held_by", "none"}}}}}}}}};
}

json attributes(json values) { return {{"type", "object_attributes"}, {"t", 4.0}, {"attributes", std::move(values)}}; }

std::string error_of(PoseMapper& mapper, const json& message) {
  try {
    (void)mapper.update(message);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("sim_poses: object attributes become attribute evidence, only the configured ones and only changes",
          "[sim_poses][attributes]") {
  PoseMapper mapper(parse_config(json::parse(R"({"attributes": {"kettle": ["lid", "filled"]}})"), kitchen()));
  const auto first = mapper.update(attributes({{"kettle", {{"lid", "open"}, {"filled", false}, {"power", "on"}}},
                                               {"cup", {{"held_by", "human"}}}}));
  REQUIRE(first);
  // power and the cup are not configured: a simulator reports more than the task takes.
  CHECK((*first)["objects"] == json({{"kettle", {{"filled", false}, {"lid", "open"}}}}));
  CHECK((*first)["t"] == 4.0);
  CHECK_FALSE(mapper.update(attributes({{"kettle", {{"lid", "open"}, {"filled", false}}}})));
  const auto filled = mapper.update(attributes({{"kettle", {{"lid", "open"}, {"filled", true}}}}));
  REQUIRE(filled);
  CHECK((*filled)["objects"] == json({{"kettle", {{"filled", true}}}}));
  CHECK(mapper.attributes().at("kettle").at("lid") == "open");
}

TEST_CASE("sim_poses: an unknown object or attribute, or a value of the wrong type, refuses the message whole",
          "[sim_poses][attributes]") {
  PoseMapper mapper(parse_config(json::parse(R"({"attributes": {"kettle": ["lid", "filled", "litres"]}})"), kitchen()));
  CHECK_THAT(error_of(mapper, attributes({{"kettle", {{"lid", "open"}}}, {"teapot", {{"lid", "open"}}}})),
             Catch::Contains("/attributes/teapot: not an object of initial_scene.json"));
  CHECK_THAT(error_of(mapper, attributes({{"kettle", {{"colour", "red"}}}})),
             Catch::Contains("/attributes/kettle/colour: not an attribute of \"kettle\" in initial_scene.json "
                             "(filled, lid, litres, power)"));
  CHECK_THAT(error_of(mapper, attributes({{"kettle", {{"lid", "open"}, {"filled", "yes"}}}})),
             Catch::Contains("/attributes/kettle/filled: found \"yes\", expected a boolean"));
  CHECK_THAT(error_of(mapper, attributes({{"kettle", {{"litres", "full"}}}})),
             Catch::Contains("/attributes/kettle/litres: found \"full\", expected a number"));
  CHECK_THAT(error_of(mapper, attributes({{"kettle", "open"}})), Catch::Contains("/attributes/kettle: expected an object"));
  CHECK_THAT(error_of(mapper, {{"attributes", 3}}), Catch::Contains("/attributes: not an object"));
  CHECK(mapper.attributes().empty());  // the valid lid in the first messages was not applied
  REQUIRE(mapper.update(attributes({{"kettle", {{"litres", 1}}}})));  // an integer is a number
}

TEST_CASE("sim_poses: the attributes config names the objects and attributes the scene does not have",
          "[sim_poses][attributes]") {
  try {
    (void)parse_config(json::parse(R"({"attributes": {"kettle": ["lid", "spout"], "teapot": ["lid"]}})"), kitchen());
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("/attributes/kettle/1: \"spout\" is not an attribute of \"kettle\""));
    CHECK_THAT(e.what(), Catch::Contains("/attributes/teapot: not an object of initial_scene.json"));
  }
  CHECK_THROWS_WITH(parse_config(json::object(), kitchen()), Catch::Contains("found neither"));
  CHECK_THROWS_WITH(parse_config(json::parse(R"({"objects": ["cup"]})"), kitchen()),
                    Catch::Contains("/regions: missing or empty"));
}
