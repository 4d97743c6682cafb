// The performance tracker on the shipped hand_layup task, fed snapshots shaped as the
// runtime publishes them: each failure class, and a run whose effects are observed.
#include <catch2/catch.hpp>

#include "auraplug/performance/tracker.hpp"
#include "aura/task/loader.hpp"

using aura::performance::Tracker;
using nlohmann::json;

namespace {

const aura::task::Task& task() {
  static const aura::task::Task t = aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup");
  return t;
}

// move_resin_to_workplace (estimated 14 s; effect resin_bottle.location = workplace).
json snap(double t, const std::string& status, int runs, double start, double end = 0.0, json observer = nullptr,
          const std::string& resin_at = "storage_area") {
  json skill = {{"status", status}, {"runs", runs}, {"last_start", start}};
  if (end > 0) skill["last_end"] = end;
  json s = {{"t", t},
            {"decisions", 0},
            {"last_decision", json::object()},
            {"events", json::array()},
            {"objects", {{"resin_bottle", {{"location", resin_at}}}}},
            {"extensions", {{"skills", {{"move_resin_to_workplace", skill}}}}},
            {"monitors", json::object()}};
  if (!observer.is_null()) s["monitors"]["perception"] = observer;
  return s;
}

json perception_saw(double t, const std::string& location) {
  return {{"t", t}, {"result", {{"objects", {{"resin_bottle", {{"location", location}}}}}}}};
}

}  // namespace

TEST_CASE("an effect the observer never reports is effect_not_observed after the timeout") {
  Tracker tracker(task(), aura::performance::parse_config({{"effect_timeout_s", 3.0}}));
  const auto started = tracker.observe(snap(1.0, "running", 1, 1.0));
  REQUIRE(started);
  CHECK((*started)["extensions"]["performance"]["skills"]["move_resin_to_workplace"]["state"] == "running");
  const auto done = tracker.observe(snap(15.0, "succeeded", 1, 1.0, 15.0, nullptr, "workplace"));
  REQUIRE(done);
  CHECK((*done)["extensions"]["performance"]["skills"]["move_resin_to_workplace"]["state"] == "checking");
  // An observer report older than the end does not count.
  CHECK_FALSE(tracker.observe(snap(17.0, "succeeded", 1, 1.0, 15.0, perception_saw(14.0, "workplace"), "workplace")));
  const auto failed = tracker.observe(snap(18.2, "succeeded", 1, 1.0, 15.0, perception_saw(14.0, "workplace"), "workplace"));
  REQUIRE(failed);
  CHECK((*failed)["events"][0]["type"] == "skill_failure");
  CHECK((*failed)["events"][0]["class"] == "effect_not_observed");
  CHECK((*failed)["events"][0]["detail"].get<std::string>().find("resin_bottle.location == workplace") != std::string::npos);
  CHECK_FALSE(failed->contains("robot"));
  REQUIRE(tracker.failures().size() == 1);
  CHECK_FALSE(tracker.observe(snap(30.0, "succeeded", 1, 1.0, 15.0, nullptr, "workplace")));  // reported once
}

TEST_CASE("an effect the observer reports in time is ok; the object elsewhere is dropped_object") {
  Tracker ok(task(), aura::performance::parse_config(json::object()));
  ok.observe(snap(1.0, "running", 1, 1.0));
  ok.observe(snap(15.0, "succeeded", 1, 1.0, 15.0, nullptr, "workplace"));
  const auto seen = ok.observe(snap(16.0, "succeeded", 1, 1.0, 15.0, perception_saw(16.0, "workplace"), "workplace"));
  REQUIRE(seen);
  CHECK((*seen)["extensions"]["performance"]["skills"]["move_resin_to_workplace"]["state"] == "ok");
  CHECK(ok.failures().empty());

  Tracker dropped(task(), aura::performance::parse_config({{"robot_error_on", {"dropped_object"}}}));
  dropped.observe(snap(1.0, "running", 1, 1.0));
  dropped.observe(snap(15.0, "succeeded", 1, 1.0, 15.0, nullptr, "workplace"));
  // Still at its start location: not yet a drop, keep waiting.
  CHECK_FALSE(dropped.observe(snap(15.5, "succeeded", 1, 1.0, 15.0, perception_saw(15.5, "storage_area"), "workplace")));
  const auto lost = dropped.observe(snap(16.0, "succeeded", 1, 1.0, 15.0, perception_saw(16.0, "human"), "workplace"));
  REQUIRE(lost);
  CHECK((*lost)["events"][0]["class"] == "dropped_object");
  CHECK((*lost)["robot"] == json({{"status", "error"}}));
}

TEST_CASE("a run past its estimate is stalled, once, and can raise a robot error") {
  Tracker tracker(task(), aura::performance::parse_config({{"stall_factor", 1.5}, {"stall_margin_s", 2.0}, {"robot_error_on", {"stalled"}}}));
  tracker.observe(snap(1.0, "running", 1, 1.0));
  CHECK_FALSE(tracker.observe(snap(23.0, "running", 1, 1.0)));  // 22 s < 14 * 1.5 + 2 = 23 s
  const auto stalled = tracker.observe(snap(24.2, "running", 1, 1.0));
  REQUIRE(stalled);
  CHECK((*stalled)["events"][0]["class"] == "stalled");
  CHECK((*stalled)["robot"] == json({{"status", "error"}}));
  CHECK_FALSE(tracker.observe(snap(30.0, "running", 1, 1.0)));
}

TEST_CASE("a decided skill that never starts, or is rejected, is not_started") {
  Tracker tracker(task(), aura::performance::parse_config({{"start_timeout_s", 2.0}}));
  json s = snap(5.0, "", 0, 0.0);
  s["extensions"]["skills"] = json::object();
  s["decisions"] = 1;
  s["last_decision"] = {{"type", "EXECUTE_ACTION"}, {"action", "move_roller_to_workplace"}};
  CHECK_FALSE(tracker.observe(s));
  s["t"] = 7.5;
  const auto missing = tracker.observe(s);
  REQUIRE(missing);
  CHECK((*missing)["events"][0]["class"] == "not_started");
  CHECK((*missing)["events"][0]["skill"] == "move_roller_to_workplace");

  // A decision whose skill starts in time is fine.
  Tracker fine(task(), aura::performance::parse_config(json::object()));
  json d = snap(5.0, "running", 1, 5.0);
  d["decisions"] = 1;
  d["last_decision"] = {{"type", "EXECUTE_ACTION"}, {"action", "move_resin_to_workplace"}};
  fine.observe(d);
  d["t"] = 9.0;
  CHECK_FALSE(fine.observe(d));
  CHECK(fine.failures().empty());

  Tracker rejected(task(), aura::performance::parse_config(json::object()));
  json r = snap(3.0, "", 0, 0.0);
  r["extensions"]["skills"] = json::object();
  r["events"] = {{{"type", "skill_rejected"}, {"skill", "clean_table"}, {"message", "no executor"}}};
  const auto refused = rejected.observe(r);
  REQUIRE(refused);
  CHECK((*refused)["events"][0]["class"] == "not_started");
  CHECK((*refused)["events"][0]["detail"].get<std::string>().find("no executor") != std::string::npos);
}
