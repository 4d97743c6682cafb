// human_keypoints messages to extensions.human_keypoints evidence (sim_poses).
#include <catch2/catch.hpp>

#include "auraplug/sim_poses/human_keypoints.hpp"

using aura::sim_poses::human_keypoints_patch;
using nlohmann::json;

namespace {

json message() {
  return {{"type", "human_keypoints"}, {"t", 2.5}, {"frame", "robot_base"}, {"names", {"left_wrist", "nose"}},
          {"points", {{-0.6, 0.1, 0.05}, {-0.85, -0.1, 0.6}}}};
}

}  // namespace

TEST_CASE("a keypoints message becomes extensions.human_keypoints with its time and source") {
  const json patch = human_keypoints_patch(message(), "event");
  const json& k = patch["extensions"]["human_keypoints"];
  CHECK(k["t"] == 2.5);
  CHECK(k["frame"] == "robot_base");
  CHECK(k["names"] == json::array({"left_wrist", "nose"}));
  CHECK(k["points"][1] == json::array({-0.85, -0.1, 0.6}));
  CHECK(k["source"] == "event");
  json empty = message();
  empty["names"] = json::array();
  empty["points"] = json::array();
  CHECK(human_keypoints_patch(empty, "datagram")["extensions"]["human_keypoints"]["points"].empty());
}

TEST_CASE("a bad keypoints message is refused naming the field") {
  json m = message();
  m["frame"] = "camera";
  CHECK_THROWS_WITH(human_keypoints_patch(m, "event"), Catch::Contains("/frame: found \"camera\", expected \"robot_base\""));
  m = message();
  m["points"][1] = {0.1, "x", 0.2};
  CHECK_THROWS_WITH(human_keypoints_patch(m, "event"), Catch::Contains("/points/1: found [0.1,\"x\",0.2], expected [x, y, z]"));
  m = message();
  m["names"].erase(1);
  CHECK_THROWS_WITH(human_keypoints_patch(m, "event"), Catch::Contains("/names: found [\"left_wrist\"], expected 2 names"));
  m = message();
  m["points"] = json::array();
  m["names"] = json::array();
  for (int i = 0; i < 34; ++i) {
    m["points"].push_back({0, 0, 0});
    m["names"].push_back("p");
  }
  CHECK_THROWS_WITH(human_keypoints_patch(m, "event"), Catch::Contains("/points"));
  m = message();
  m.erase("t");
  CHECK_THROWS_WITH(human_keypoints_patch(m, "event"), Catch::Contains("/t"));
}
