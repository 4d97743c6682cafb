// The activity gate: mean keypoint displacement against the threshold, the hold, a person
// leaving, and the always-on fallback while the pose source is unavailable.
#include <catch2/catch.hpp>

#include <opencv2/core.hpp>

#include "auraplug/activity/activity_gate.hpp"
#include "pose_server.hpp"

using aura::activity::ActivityGate;
using aura::activity::parse_config;

namespace {

aura::pose::PoseMessage body_at(double dx, double score = 0.9) {
  aura::pose::Body b;
  for (int k = 0; k < 5; ++k) b.keypoints.push_back({100.0 + dx + k, 50.0 + 10 * k, score});
  aura::pose::PoseMessage m;
  m.bodies = std::vector<aura::pose::Body>{b};
  return m;
}

aura::pose::PoseMessage nobody() {
  aura::pose::PoseMessage m;
  m.bodies.emplace();
  return m;
}

const nlohmann::json kTask = {
    {"state_schema", {{"variables", {{"activity_active", {{"type", "boolean"}, {"default", true}}}}}}}};

}  // namespace

TEST_CASE("mean displacement over the keypoints seen in both frames") {
  aura::pose::Body a, b;
  a.keypoints = {{0, 0, 1}, {10, 0, 1}, {0, 0, 0.1}};
  b.keypoints = {{3, 4, 1}, {10, 0, 1}, {100, 100, 1}};
  CHECK(*aura::activity::mean_displacement(a, b, 0.3) == Approx(2.5));  // (5 + 0) / 2; the third is not seen in a
  CHECK_FALSE(aura::activity::mean_displacement(a, b, 1.1));
  b.keypoints.resize(1);
  CHECK(*aura::activity::mean_displacement(a, b, 0.3) == Approx(5.0));
}

TEST_CASE("the gate opens above the threshold, holds, and closes when the person stands still") {
  ActivityGate gate(parse_config({{"threshold_px", 4.0}, {"hold_s", 0.5}, {"state_variable", "activity_active"}}, kTask));
  // Before any keypoints: always on, and it says so.
  const auto start = gate.tick(0.0);
  REQUIRE(start);
  CHECK((*start)["extensions"]["activity"]["fallback"] == true);
  CHECK((*start)["extensions"]["activity"]["active"] == true);
  CHECK((*start)["extensions"]["activity"]["reason"].get<std::string>().find("received yet") != std::string::npos);

  // Still: the first observation leaves the fallback, with no motion the gate is idle.
  const auto first = gate.observe(body_at(0), 0.1);
  REQUIRE(first);
  CHECK((*first)["extensions"]["activity"] ==
        nlohmann::json({{"active", false}, {"displacement_px", nullptr}, {"fallback", false}, {"reason", nullptr}, {"source", "events"}}));
  CHECK((*first)["state"]["activity_active"] == false);
  CHECK_FALSE(gate.observe(body_at(2), 0.2));  // 2 px: below 4

  const auto moving = gate.observe(body_at(10), 0.3);  // 8 px
  REQUIRE(moving);
  CHECK((*moving)["extensions"]["activity"]["active"] == true);
  CHECK((*moving)["extensions"]["activity"]["displacement_px"] == Approx(8.0));
  CHECK((*moving)["state"]["activity_active"] == true);
  CHECK_FALSE(gate.observe(body_at(10), 0.6));  // still within hold_s
  CHECK_FALSE(gate.tick(0.7));
  const auto closed = gate.observe(body_at(10), 0.9);
  REQUIRE(closed);
  CHECK((*closed)["extensions"]["activity"]["active"] == false);

  // A person leaving is no activity (not a fallback).
  gate.observe(body_at(30), 1.0);
  CHECK(gate.active());
  CHECK_FALSE(gate.observe(nobody(), 1.1));
  const auto gone = gate.observe(nobody(), 1.6);
  REQUIRE(gone);
  CHECK((*gone)["extensions"]["activity"]["active"] == false);
  CHECK((*gone)["extensions"]["activity"]["fallback"] == false);
  // Reappearing far away is not motion: there is no previous body to compare with.
  CHECK_FALSE(gate.observe(body_at(500), 1.7));
}

TEST_CASE("low-score keypoints do not count as motion") {
  ActivityGate gate(parse_config({{"min_keypoint_score", 0.5}}, kTask));
  gate.observe(body_at(0, 0.2), 0.0);
  CHECK_FALSE(gate.observe(body_at(50, 0.2), 0.1));
  CHECK_FALSE(gate.active());
}

TEST_CASE("stale keypoints and a failing service fall back to always-on") {
  ActivityGate gate(parse_config({{"stale_after_s", 1.0}}, kTask));
  gate.observe(body_at(0), 0.0);
  CHECK_FALSE(gate.tick(0.9));
  const auto stale = gate.tick(1.5);
  REQUIRE(stale);
  CHECK((*stale)["extensions"]["activity"]["fallback"] == true);
  CHECK((*stale)["extensions"]["activity"]["active"] == true);
  CHECK((*stale)["extensions"]["activity"]["reason"] == "no keypoints for 1.5 s: gate always on");

  gate.observe(body_at(0), 2.0);
  CHECK_FALSE(gate.fallback());
  const auto down = gate.unavailable("connection refused", 2.1);
  REQUIRE(down);
  CHECK((*down)["extensions"]["activity"]["reason"].get<std::string>().find("connection refused") != std::string::npos);
  CHECK_FALSE(gate.unavailable("connection refused", 2.2));  // said once per outage
}

TEST_CASE("the gate reads bodies from the HTTP pose service") {
  aura::test::PoseServer server;
  aura::pose::HttpPoseClient client({server.url(), 5.0, 90});
  ActivityGate gate(parse_config({{"source", "http"}, {"http", {{"url", server.url()}}}, {"threshold_px", 5.0}}, kTask));
  const auto frame_with_bright_column = [](int x) {
    cv::Mat m(48, 96, CV_8UC3, cv::Scalar(150, 150, 150));
    m.col(x).setTo(cv::Scalar(255, 255, 255));
    return m;
  };
  const auto observe = [&](int x, double t) {
    const cv::Mat m = frame_with_bright_column(x);
    return gate.observe(client.request({m.data, m.cols, m.rows, static_cast<std::size_t>(m.step[0])}, {"bodies"}), t);
  };
  REQUIRE(observe(10, 0.0));  // leaves the initial fallback, idle
  CHECK_FALSE(gate.active());
  CHECK_FALSE(observe(11, 0.1));
  const auto moved = observe(60, 0.2);
  REQUIRE(moved);
  CHECK((*moved)["extensions"]["activity"]["active"] == true);
  CHECK((*moved)["extensions"]["activity"]["source"] == "http");
}

TEST_CASE("activity config errors name the field") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(parse_config({{"state_variable", "busy"}}, kTask), Contains("/state_variable") && Contains("\"busy\""));
  CHECK_THROWS_WITH(parse_config({{"source", "http"}}, kTask), Contains("/http/url"));
}
