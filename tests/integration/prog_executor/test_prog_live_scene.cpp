// The live scene (issue #20): the prog executor, loaded as a shared object through the real C
// ABI, checks a skill at its start against the static scene plus the objects the world
// model places (the test's host serves the world). A panel the person leaned between two
// taught positions (world evidence: panel.location == path) blocks the straight movej, so
// the skill is refused before the robot moves, naming the bodies and the clearance; with
// the panel aside the same program runs; with plan=true the planner routes round the
// panel, and the motion_planned event carries a path that an independent checker finds
// clear of it. Fixture: tests/fixtures/live_scene (collision_scene.json "objects").
#include <catch2/catch.hpp>

#include <aura/plugin.h>
#include <dlfcn.h>

#include <filesystem>
#include <fstream>
#include <mutex>

#include <nlohmann/json.hpp>

#include "aura/action/collision.hpp"
#include "aura/action/kinematics.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
namespace act = aura::action;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/live_scene";
const fs::path kPlugin = fs::path(AURA_BINARY_DIR) / "lib/aura/plugins/aura_prog.so";
constexpr std::int64_t kMs = 1'000'000;

std::string view(aura_string_view s) { return {s.data ? s.data : "", s.size}; }
aura_string_view view(const std::string& s) { return {s.data(), s.size()}; }

struct TestHost {
  std::mutex mutex;
  std::int64_t now = 1'000 * kMs;
  std::string task;
  std::string panel_at = "path";  // the world model's panel.location
  std::vector<json> evidence;
  std::vector<std::string> logs;
  aura_host_api api{};

  TestHost() {
    json named;
    std::ifstream(kTask / "named_positions.json") >> named;
    task = json{{"name", "live_scene"}, {"task_dir", kTask.string()}, {"named_positions", named}, {"skills", json::object()}}.dump();
    api.struct_size = sizeof(aura_host_api);
    api.abi_major = AURA_ABI_VERSION_MAJOR;
    api.abi_minor = AURA_ABI_VERSION_MINOR;
    api.log = [](aura_host_context* c, aura_log_level, aura_string_view m) {
      auto* h = reinterpret_cast<TestHost*>(c);
      std::lock_guard l(h->mutex);
      h->logs.push_back(view(m));
    };
    api.now_ns = [](aura_host_context* c) -> std::int64_t { return reinterpret_cast<TestHost*>(c)->now; };
    api.emit_evidence = [](aura_host_context* c, aura_string_view patch) -> aura_status {
      auto* h = reinterpret_cast<TestHost*>(c);
      std::lock_guard l(h->mutex);
      h->evidence.push_back(json::parse(view(patch)));
      return AURA_OK;
    };
    api.read_world = [](aura_host_context* c, aura_string_callback cb, void* user) -> aura_status {
      auto* h = reinterpret_cast<TestHost*>(c);
      const std::string w = json{{"objects", {{"panel", {{"class", "panel"}, {"location", h->panel_at}}}}},
                                 {"agents", {{"robot", {{"kind", "robot"}}}, {"human", {{"kind", "human"}}}}}}
                                .dump();
      cb(user, view(w));
      return AURA_OK;
    };
    api.read_task = [](aura_host_context* c, aura_string_callback cb, void* user) -> aura_status {
      cb(user, view(reinterpret_cast<TestHost*>(c)->task));
      return AURA_OK;
    };
    api.run_finished = [](aura_host_context*, std::uint64_t, std::int32_t, aura_string_view) {};
  }
  aura_host_context* ctx() { return reinterpret_cast<aura_host_context*>(this); }

  std::vector<json> events(const std::string& type) {
    std::lock_guard l(mutex);
    std::vector<json> out;
    for (const auto& e : evidence)
      for (const auto& ev : e.value("events", json::array()))
        if (ev.value("type", "") == type) out.push_back(ev);
    return out;
  }
  std::optional<act::Joints> last_joints() {
    std::lock_guard l(mutex);
    for (auto it = evidence.rbegin(); it != evidence.rend(); ++it)
      if (it->contains("extensions") && (*it)["extensions"].contains("robot") && (*it)["extensions"]["robot"].contains("joints")) {
        act::Joints q;
        for (int i = 0; i < 6; ++i) q[i] = (*it)["extensions"]["robot"]["joints"][static_cast<std::size_t>(i)].get<double>();
        return q;
      }
    return std::nullopt;
  }
};

struct Plugin {
  void* handle = nullptr;
  const aura_plugin_descriptor* d = nullptr;
  aura_instance* self = nullptr;
  explicit Plugin(TestHost& host) {
    handle = ::dlopen(kPlugin.c_str(), RTLD_NOW | RTLD_LOCAL);
    REQUIRE(handle != nullptr);
    auto entry = reinterpret_cast<aura_plugin_entry_fn>(::dlsym(handle, AURA_PLUGIN_ENTRY_NAME));
    d = entry(AURA_ABI_VERSION_MAJOR, AURA_ABI_VERSION_MINOR);
    REQUIRE(d != nullptr);
    const std::string config = json{{"evidence_rate_hz", 50}, {"initial_position", "left_of_shelf"}}.dump();
    const aura_status s = d->create(&host.api, host.ctx(), view(config), &self);
    INFO(view(d->last_error(nullptr)));
    REQUIRE(s == AURA_OK);
  }
  ~Plugin() {
    if (self) d->destroy(self);
    ::dlclose(handle);
  }
  aura_status start(const json& invocation, std::uint64_t& run) {
    return d->skill_executor->start(self, view(invocation.dump()), &run);
  }
  std::string error() const { return view(d->last_error(self)); }
  // Steps host time until the run ends; returns its state.
  std::int32_t run_to_end(TestHost& host, std::uint64_t run) {
    aura_run_status st{};
    st.struct_size = sizeof(st);
    for (int i = 0; i < 3000; ++i) {
      host.now += 50 * kMs;
      REQUIRE(d->skill_executor->status(self, run, &st) == AURA_OK);
      if (st.state != AURA_RUN_RUNNING) return st.state;
    }
    return st.state;
  }
};

json sweep(const std::string& move, const json& parameters = json::object()) {
  return {{"skill", "sweep"},
          {"parameters", parameters},
          {"skill_definition", {{"id", "sweep"}, {"executor", "prog"}, {"x-inline-program", {"set_speed(0.5)", move}}}}};
}

act::Joints joints_of(const std::string& name) {
  json named;
  std::ifstream(kTask / "named_positions.json") >> named;
  act::Joints q;
  for (int i = 0; i < 6; ++i) q[i] = named["positions"][name]["joints"][static_cast<std::size_t>(i)].get<double>();
  return q;
}

// The panel at the fixture's "path" place, in a checker of the test's own (finer resolution).
act::CollisionChecker panel_checker() {
  act::CollisionScene scene;
  act::SceneBox panel;
  panel.name = "panel";
  panel.pose.translation() = Eigen::Vector3d(-0.61, -0.11, 0.3);
  panel.size = Eigen::Vector3d(0.1, 0.03, 0.6);
  scene.boxes.push_back(panel);
  scene.planes.push_back(act::ScenePlane{"bench", Eigen::Vector3d::UnitZ(), -0.05});
  act::CollisionOptions fine;
  fine.resolution = 0.005;
  return act::CollisionChecker(scene, fine);
}

}  // namespace

TEST_CASE("live scene: a panel the person put on the path refuses the skill before the robot moves") {
  TestHost host;
  Plugin plugin(host);
  const act::Joints left = joints_of("left_of_shelf"), right = joints_of("right_of_shelf");
  REQUIRE(panel_checker().check_segment(left, right).collides);  // the fixture's premise
  std::uint64_t run = 0;

  host.panel_at = "path";
  REQUIRE(plugin.start(sweep("movej(right_of_shelf)"), run) == AURA_INVALID_ARGUMENT);
  const std::string error = plugin.error();
  INFO(error);
  CHECK_THAT(error, Catch::Contains("the motion check refuses the program before the robot moves"));
  CHECK_THAT(error, Catch::Contains("live objects: panel (box"));
  CHECK_THAT(error, Catch::Contains("collides with panel (clearance -"));
  CHECK_THAT(error, Catch::Contains("segment 1 (movej(right_of_shelf))"));
  host.now += 500 * kMs;
  std::uint64_t none = 0;
  (void)plugin.start(sweep("movej(left_of_shelf)"), none);  // a no-op run only to step the twin
  (void)plugin.run_to_end(host, none);
  REQUIRE(host.last_joints());
  CHECK((*host.last_joints() - left).cwiseAbs().maxCoeff() < 1e-9);  // it never moved

  SECTION("the same program passes with the panel elsewhere, or held by the person") {
    for (const std::string at : {"aside", "human"}) {
      host.panel_at = at;
      REQUIRE(plugin.start(sweep("movej(right_of_shelf)"), run) == AURA_OK);
      CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
      CHECK((*host.last_joints() - right).cwiseAbs().maxCoeff() < 1e-3);
      REQUIRE(plugin.start(sweep("movej(left_of_shelf)"), run) == AURA_OK);  // and back
      CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
    }
  }
  SECTION("a skill acting on the panel does not avoid it") {
    REQUIRE(plugin.start(sweep("movej(right_of_shelf)", {{"item", "panel"}}), run) == AURA_OK);
    CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
  }
}

TEST_CASE("live scene: with plan=true the planner routes round the moved panel, and the event carries the path") {
  TestHost host;
  Plugin plugin(host);
  const act::Joints left = joints_of("left_of_shelf"), right = joints_of("right_of_shelf");
  std::uint64_t run = 0;
  host.panel_at = "path";
  REQUIRE(plugin.start(sweep("movej(right_of_shelf, plan=true)"), run) == AURA_OK);
  CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
  CHECK((*host.last_joints() - right).cwiseAbs().maxCoeff() < 1e-3);
  const auto planned = host.events("motion_planned");
  REQUIRE(planned.size() == 1);
  const json& e = planned[0];
  CHECK(e["run"] == run);
  CHECK(e["skill"] == "sweep");
  CHECK_THAT(e["scene"].get<std::string>(), Catch::Contains("panel"));
  std::vector<act::Joints> path;
  for (const auto& w : e["waypoints"]) {
    act::Joints q;
    for (int i = 0; i < 6; ++i) q[i] = w[static_cast<std::size_t>(i)].get<double>();
    path.push_back(q);
  }
  REQUIRE(path.size() >= 3);
  CHECK((path.front() - left).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((path.back() - right).cwiseAbs().maxCoeff() < 1e-9);
  REQUIRE(e["tcp_m"].size() == path.size());
  CHECK(e["length_rad"].get<double>() > (right - left).norm());
  CHECK(e["planning_time_s"].get<double>() > 0.0);
  const act::SegmentReport along = panel_checker().check_path(path);
  INFO(along.closest.body_a << " vs " << along.closest.body_b << " at " << along.closest.clearance);
  CHECK_FALSE(along.collides);

  // With the panel aside the straight move is clear: nothing is planned.
  host.panel_at = "aside";
  REQUIRE(plugin.start(sweep("movej(left_of_shelf, plan=true)"), run) == AURA_OK);
  CHECK(plugin.run_to_end(host, run) == AURA_RUN_SUCCEEDED);
  CHECK(host.events("motion_planned").size() == 1);
}
