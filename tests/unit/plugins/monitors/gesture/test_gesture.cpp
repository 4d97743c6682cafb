// The gesture classifier, its hysteresis and the monitor's patches (safety stop/resume).
#include <catch2/catch.hpp>

#include "auraplug/gesture/gesture_monitor.hpp"
#include "hand_model.hpp"

using aura::gesture::Gesture;
using aura::test::HandSpec;
using aura::test::make_hand;

namespace {

Gesture classify(const HandSpec& spec) {
  return aura::gesture::classify(make_hand(spec), aura::gesture::ClassifierConfig{});
}

aura::pose::PoseMessage frame(const std::vector<HandSpec>& specs) {
  aura::pose::PoseMessage m;
  m.hands.emplace();
  for (const auto& s : specs) m.hands->push_back(make_hand(s));
  return m;
}

const nlohmann::json kTask = {
    {"state_schema",
     {{"variables",
       {{"safety_stop", {{"type", "boolean"}, {"default", false}}}, {"layers", {{"type", "integer"}, {"default", 0}}}}}}}};

}  // namespace

TEST_CASE("each gesture is recognised at any scale, position and small tilt, with or without depth") {
  const std::pair<HandSpec, Gesture> cases[] = {{aura::test::open_palm(), Gesture::open_palm},
                                                {aura::test::pointing_up(), Gesture::pointing_up},
                                                {aura::test::victory(), Gesture::victory},
                                                {aura::test::thumb_up(), Gesture::thumb_up},
                                                {aura::test::fist(), Gesture::none}};
  for (const auto& [base, expected] : cases) {
    for (double scale : {30.0, 100.0, 400.0}) {
      for (double tilt : {-20.0, 0.0, 20.0}) {
        for (bool in_plane : {false, true}) {
          HandSpec s = base;
          s.scale = scale;
          s.rotation_deg += tilt;
          s.x = 50 + scale;
          s.curl_in_plane = in_plane;
          INFO(aura::gesture::to_string(expected) << " scale " << scale << " tilt " << tilt << " in-plane " << in_plane);
          CHECK(classify(s) == expected);
        }
      }
    }
  }
}

TEST_CASE("direction matters for Pointing_Up and Thumb_Up, not for Open_Palm and Victory") {
  HandSpec s = aura::test::pointing_up();
  s.rotation_deg = 90;  // pointing sideways
  CHECK(classify(s) == Gesture::none);
  s.rotation_deg = 180;  // pointing down
  CHECK(classify(s) == Gesture::none);
  HandSpec t = aura::test::thumb_up();
  t.rotation_deg += 180;  // thumb down
  CHECK(classify(t) == Gesture::none);
  HandSpec o = aura::test::open_palm();
  o.rotation_deg = 90;
  CHECK(classify(o) == Gesture::open_palm);
  HandSpec v = aura::test::victory();
  v.rotation_deg = -70;
  CHECK(classify(v) == Gesture::victory);
}

TEST_CASE("finger combinations that are no gesture give none") {
  CHECK(classify({true, true, true, true, false}) == Gesture::none);   // pinky folded
  CHECK(classify({false, true, true, true, false}) == Gesture::none);  // three fingers
  CHECK(classify({true, false, false, false, true}) == Gesture::none);
  HandSpec fist = aura::test::fist();
  const auto reading = aura::gesture::read_hand(make_hand(fist), {});
  for (auto f : reading.fingers) CHECK(f == aura::gesture::FingerState::folded);
}

TEST_CASE("gesture names round-trip") {
  for (Gesture g : {Gesture::none, Gesture::open_palm, Gesture::pointing_up, Gesture::thumb_up, Gesture::victory})
    CHECK(aura::gesture::gesture_from_string(aura::gesture::to_string(g)) == g);
  CHECK_FALSE(aura::gesture::gesture_from_string("open_palm"));
}

TEST_CASE("hysteresis: a class must hold enter_frames to become stable and exit_frames to leave") {
  aura::gesture::Hysteresis h(3, 4);
  CHECK_FALSE(h.observe(Gesture::open_palm));
  CHECK_FALSE(h.observe(Gesture::open_palm));
  CHECK(h.observe(Gesture::open_palm) == Gesture::open_palm);
  // Flicker shorter than exit_frames keeps it.
  CHECK_FALSE(h.observe(Gesture::none));
  CHECK_FALSE(h.observe(Gesture::none));
  CHECK_FALSE(h.observe(Gesture::open_palm));
  CHECK(h.stable() == Gesture::open_palm);
  // A one-frame different class is not enough either.
  CHECK_FALSE(h.observe(Gesture::victory));
  CHECK_FALSE(h.observe(Gesture::open_palm));
  // Four frames of nothing leave it.
  for (int i = 0; i < 3; ++i) CHECK_FALSE(h.observe(Gesture::none));
  CHECK(h.observe(Gesture::none) == Gesture::none);
  // Another class that reaches enter_frames replaces a stable one at once.
  for (int i = 0; i < 2; ++i) h.observe(Gesture::thumb_up);
  CHECK(h.observe(Gesture::thumb_up) == Gesture::thumb_up);
  h.observe(Gesture::pointing_up);
  h.observe(Gesture::pointing_up);
  CHECK(h.observe(Gesture::pointing_up) == Gesture::pointing_up);
}

TEST_CASE("the monitor raises a latched safety stop and resumes, with events the engine matches") {
  auto config = aura::gesture::parse_config({{"stop_variable", "safety_stop"}, {"enter_frames", 2}}, kTask);
  aura::gesture::GestureMonitor monitor(config);
  CHECK_FALSE(monitor.observe(frame({aura::test::open_palm()}), 1.0));
  const auto stop = monitor.observe(frame({aura::test::open_palm()}), 1.1);
  REQUIRE(stop);
  CHECK((*stop)["events"][0] == nlohmann::json({{"type", "gesture"}, {"gesture", "Open_Palm"}, {"hand", "Right"}, {"score", 1.0}}));
  CHECK((*stop)["events"][1] == nlohmann::json({{"type", "safety_stop"}, {"gesture", "Open_Palm"}}));
  CHECK((*stop)["state"] == nlohmann::json({{"safety_stop", true}}));
  CHECK((*stop)["extensions"]["gesture"]["class"] == "Open_Palm");
  CHECK((*stop)["extensions"]["gesture"]["stopped"] == true);
  CHECK(monitor.stopped());

  // Hand leaves: the class goes to none after exit_frames, the stop stays latched.
  std::optional<nlohmann::json> gone;
  for (int i = 0; i < 5 && !gone; ++i) gone = monitor.observe(frame({}), 2.0 + i * 0.1);
  REQUIRE(gone);
  CHECK_FALSE(gone->contains("events"));
  CHECK_FALSE(gone->contains("state"));
  CHECK((*gone)["extensions"]["gesture"]["class"] == "none");
  CHECK(monitor.stopped());

  // Pointing_Up while stopped: a gesture event but no second safety_stop.
  monitor.observe(frame({aura::test::pointing_up()}), 3.0);
  const auto point = monitor.observe(frame({aura::test::pointing_up()}), 3.1);
  REQUIRE(point);
  REQUIRE((*point)["events"].size() == 1);
  CHECK((*point)["events"][0]["gesture"] == "Pointing_Up");

  // Thumb_Up resumes.
  monitor.observe(frame({aura::test::thumb_up()}), 4.0);
  const auto resume = monitor.observe(frame({aura::test::thumb_up()}), 4.1);
  REQUIRE(resume);
  CHECK((*resume)["events"][1] == nlohmann::json({{"type", "safety_resume"}, {"gesture", "Thumb_Up"}}));
  CHECK((*resume)["state"] == nlohmann::json({{"safety_stop", false}}));
  CHECK_FALSE(monitor.stopped());
  CHECK((*resume)["extensions"]["gesture"]["since"] == 4.1);
}

TEST_CASE("with two hands the stop gesture wins; low-score hands and messages without hands are ignored") {
  aura::gesture::GestureMonitor monitor(aura::gesture::parse_config({{"enter_frames", 1}}, kTask));
  const auto both = monitor.observe(frame({aura::test::thumb_up(), aura::test::open_palm()}), 0.0);
  REQUIRE(both);
  CHECK((*both)["events"][0]["gesture"] == "Open_Palm");
  CHECK_FALSE(both->contains("state"));  // no stop_variable configured

  aura::gesture::GestureMonitor other(aura::gesture::parse_config({{"enter_frames", 1}}, kTask));
  auto weak = frame({aura::test::open_palm()});
  (*weak.hands)[0].score = 0.2;
  CHECK_FALSE(other.observe(weak, 0.0));
  CHECK_FALSE(other.observe(aura::pose::PoseMessage{}, 0.1));  // a body-only message
  CHECK(other.stable() == Gesture::none);
}

TEST_CASE("an unavailable pose source is reported once, and recovery clears it") {
  aura::gesture::GestureMonitor monitor(aura::gesture::parse_config({{"source", "http"}, {"http", {{"url", "http://127.0.0.1:1/"}}}}, kTask));
  const auto down = monitor.unavailable("connection refused");
  REQUIRE(down);
  CHECK((*down)["extensions"]["gesture"]["available"] == false);
  CHECK((*down)["extensions"]["gesture"]["reason"] == "connection refused");
  CHECK_FALSE(monitor.unavailable("connection refused"));
  const auto back = monitor.observe(frame({}), 1.0);
  REQUIRE(back);
  CHECK((*back)["extensions"]["gesture"]["available"] == true);
  CHECK((*back)["extensions"]["gesture"]["reason"].is_null());
}

TEST_CASE("config errors name the field and what was expected") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(aura::gesture::parse_config({{"stop_variable", "nope"}}, kTask),
                    Contains("/stop_variable") && Contains("\"nope\"") && Contains("boolean variable"));
  CHECK_THROWS_WITH(aura::gesture::parse_config({{"stop_variable", "layers"}}, kTask),
                    Contains("has type integer, expected boolean"));
  CHECK_THROWS_WITH(aura::gesture::parse_config({{"source", "http"}}, kTask), Contains("/http/url"));
  CHECK_THROWS_WITH(aura::gesture::parse_config({{"classifier", {{"extended_max_bend_deg", 90}, {"folded_min_bend_deg", 60}}}}, kTask),
                    Contains("folded_min_bend_deg"));
}
