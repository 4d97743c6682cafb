// The pose message parser: the accepted point forms, normalized coordinates, and errors
// that name the JSON pointer.
#include <catch2/catch.hpp>

#include "auraplug/pose/pose_message.hpp"
#include "hand_model.hpp"

using aura::pose::parse_pose_message;
using aura::pose::parse_pose_text;
using Catch::Matchers::Contains;

TEST_CASE("hands parse from arrays and objects; bodies with scores") {
  const auto hand = aura::test::make_hand(aura::test::open_palm());
  nlohmann::json message = {{"hands", {aura::test::hand_json(hand)}}};
  message["hands"][0]["landmarks"][3] = {{"x", 1.5}, {"y", 2.5}};
  message["bodies"] = {{{"keypoints", {{10, 20}, {30, 40, 0.25}, {{"x", 5}, {"y", 6}, {"score", 0.5}}}}, {"score", 0.8}}};
  const auto m = parse_pose_message(message, "event");
  REQUIRE(m.hands);
  REQUIRE(m.hands->size() == 1);
  CHECK((*m.hands)[0].landmarks[8].y == Approx(hand.landmarks[8].y));
  CHECK((*m.hands)[0].landmarks[3].x == 1.5);
  CHECK((*m.hands)[0].landmarks[3].z == 0.0);
  CHECK((*m.hands)[0].handedness == "Right");
  REQUIRE(m.bodies);
  const auto& k = (*m.bodies)[0].keypoints;
  REQUIRE(k.size() == 3);
  CHECK(k[0].score == 1.0);
  CHECK(k[1].score == 0.25);
  CHECK(k[2].x == 5);
  CHECK((*m.bodies)[0].score == 0.8);
}

TEST_CASE("absent lists are not reported, empty ones are") {
  const auto none = parse_pose_text(R"({"t": 1, "type": "hand_landmarks"})", "event");
  CHECK_FALSE(none.hands);
  CHECK_FALSE(none.bodies);
  const auto empty = parse_pose_text(R"({"hands": []})", "event");
  REQUIRE(empty.hands);
  CHECK(empty.hands->empty());
}

TEST_CASE("normalized coordinates are scaled to pixels") {
  const auto m = parse_pose_text(R"({"normalized": true, "width": 200, "height": 100,
                                     "bodies": [{"keypoints": [[0.5, 0.5], [1, 0]]}]})", "event");
  CHECK((*m.bodies)[0].keypoints[0].x == 100);
  CHECK((*m.bodies)[0].keypoints[0].y == 50);
  CHECK((*m.bodies)[0].keypoints[1].x == 200);
  CHECK_THROWS_WITH(parse_pose_text(R"({"normalized": true, "bodies": []})", "event"), Contains("/width"));
}

TEST_CASE("bad messages are refused with the pointer, what was found and what was expected") {
  const auto hand = aura::test::hand_json(aura::test::make_hand(aura::test::open_palm()));
  nlohmann::json short_hand = {{"hands", {hand}}};
  short_hand["hands"][0]["landmarks"].erase(20);
  CHECK_THROWS_WITH(parse_pose_message(short_hand, "event"),
                    Contains("event: /hands/0/landmarks: found an array of 20, expected 21 landmarks"));
  nlohmann::json bad_point = {{"hands", {hand}}};
  bad_point["hands"][0]["landmarks"][7][1] = "up";
  CHECK_THROWS_WITH(parse_pose_message(bad_point, "event"), Contains("/hands/0/landmarks/7/1: found a string, expected a number"));
  CHECK_THROWS_WITH(parse_pose_text(R"({"hands": {}})", "event"), Contains("/hands: found an object, expected an array"));
  CHECK_THROWS_WITH(parse_pose_text(R"({"bodies": [{"keypoints": [[1, 2, 3]]}]})", "event"),
                    Contains("/bodies/0/keypoints/0") && Contains("score in 0..1"));
  CHECK_THROWS_WITH(parse_pose_text(R"({"hands": [{"score": 0.5}]})", "event"), Contains("/hands/0/landmarks: found nothing"));
  CHECK_THROWS_WITH(parse_pose_text(R"([1, 2])", "event"), Contains("expected a pose message object"));
  CHECK_THROWS_AS(parse_pose_text(R"({"hands": [)", "event"), aura::pose::PoseMessageError);
  CHECK_THROWS_AS(parse_pose_text(R"({"bodies": [{"keypoints": [[1e999, 2]]}]})", "event"), aura::pose::PoseMessageError);
}
