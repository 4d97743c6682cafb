// Process isolation (aura/plugin/isolation.hpp): the same fixture .so in aura-plugin-runner
// behaves as in-process (evidence, logs, read_world, errors), frames arrive intact through
// shared memory, and each fault -- SIGSEGV, abort(), a hang past the deadline, a leak past
// the memory limit -- fails the call with the reason, leaves the host alive, and is
// survived by a restart with the same config, up to max_restarts.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <unistd.h>

#include "aura/plugin/instance.hpp"
#include "aura/plugin/isolation.hpp"
#include "fixtures.hpp"

using namespace aura::plugin;

namespace {

aura::task::Isolation isolation(double deadline_s = 5.0, int max_restarts = 3, double backoff_s = 0.0) {
  aura::task::Isolation iso;
  iso.process = true;
  iso.deadline_s = deadline_s;
  iso.max_restarts = max_restarts;
  iso.restart_backoff_s = backoff_s;
  return iso;
}

struct Isolated {
  Isolated(const std::string& plugin, const nlohmann::json& config, const aura::task::Isolation& iso)
      : loaded(load_isolated_plugin(fixtures::plugin(plugin), plugin, Kind::monitor)),
        instance(loaded, "iso", isolated_config(*loaded, "iso", config, iso), services) {}
  DefaultHostServices services{R"({"cycle": 7})"};
  std::shared_ptr<const LoadedPlugin> loaded;
  MonitorInstance instance;
};

// A 640x480 BGR frame whose bytes are a pattern of the sequence.
struct Frame {
  explicit Frame(std::uint64_t seq) : pixels(640 * 480 * 3) {
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>((i * 7 + seq) & 0xff);
    view.width = 640;
    view.height = 480;
    view.stride = 640 * 3;
    view.sequence = seq;
    view.timestamp_ns = static_cast<std::int64_t>(seq) * 100'000'000;
    view.stream = "workspace";
    view.data = pixels.data();
  }
  std::vector<std::uint8_t> pixels;
  FrameView view;
};

std::string call_error(MonitorInstance& m, std::uint64_t seq) {
  Frame f(seq);
  try {
    m.on_frame(f.view);
  } catch (const PluginCallError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST_CASE("an isolated monitor is the same plugin: description, evidence, errors") {
  Isolated m("fixture_monitor", {{"emit_on_frame", true}}, isolation());
  CHECK(m.loaded->isolated());
  CHECK(m.instance.plugin().name == "fixture_monitor");
  CHECK(m.instance.plugin().version == "0.3.1");
  const auto state = m.instance.isolation();
  REQUIRE(state);
  CHECK(state->pid > 0);
  CHECK(state->pid != ::getpid());
  CHECK_FALSE(state->down);
  m.instance.start();
  m.instance.on_frame(Frame(41).view);
  const auto evidence = m.services.evidence();
  REQUIRE(evidence.size() == 1);
  CHECK(evidence[0].source == "iso");
  CHECK(evidence[0].patch == nlohmann::json::parse(R"({"state": {"fixture_frames": 41}})"));
  // The plugin's own refusal comes back with its status and reason, and is no fault.
  Frame empty(1);
  empty.view.width = 0;
  try {
    m.instance.on_frame(empty.view);
    FAIL("expected a PluginCallError");
  } catch (const PluginCallError& e) {
    CHECK(e.status() == AURA_INVALID_ARGUMENT);
    CHECK(std::string(e.what()).find("frame has no pixels") != std::string::npos);
  }
  CHECK_FALSE(m.instance.isolation()->down);
  m.instance.stop();
  CHECK_FALSE(m.instance.running());
}

TEST_CASE("a plugin that is not one is refused by the runner with the loader's message") {
  try {
    load_isolated_plugin(fixtures::plugin("fixture_no_entry"), "fixture_no_entry", Kind::monitor);
    FAIL("expected a PluginError");
  } catch (const PluginError& e) {
    CHECK(e.code() == ErrorCode::not_a_plugin);
    CHECK(std::string(e.what()).find("does not export aura_plugin_entry") != std::string::npos);
  }
  CHECK_THROWS_AS(load_isolated_plugin(fixtures::plugin("fixture_engine"), "fixture_engine", Kind::monitor), PluginError);
}

TEST_CASE("a segfault or an abort in an isolated monitor fails the call with the signal, then it restarts") {
  for (const auto& [plugin, signal] : std::vector<std::pair<std::string, std::string>>{
           {"fixture_segv", "SIGSEGV"}, {"fixture_abort", "SIGABRT"}}) {
    INFO(plugin);
    Isolated m(plugin, {{"after_frames", 2}}, isolation());
    m.instance.start();
    const auto first_pid = m.instance.isolation()->pid;
    CHECK(call_error(m.instance, 1).empty());
    CHECK(call_error(m.instance, 2).empty());
    const std::string error = call_error(m.instance, 3);
    CHECK(error.find(signal) != std::string::npos);
    CHECK(error.find("during on_frame") != std::string::npos);
    auto state = m.instance.isolation();
    REQUIRE(state->faults.size() == 1);
    CHECK(state->faults[0].find(signal) != std::string::npos);
    CHECK(state->down);
    CHECK(state->retry_due);  // no backoff here
    // The next frame starts a new runner: created again with the same config, started.
    CHECK(call_error(m.instance, 4).empty());
    state = m.instance.isolation();
    CHECK_FALSE(state->down);
    CHECK(state->restarts == 1);
    CHECK(state->pid != first_pid);
    // Evidence of both processes reached the host; the new one counts its frames afresh.
    const auto evidence = m.services.evidence();
    REQUIRE(evidence.size() == 3);
    CHECK(evidence[2].patch["events"][0]["n"] == 1);
    CHECK(evidence[2].patch["events"][0]["sequence"] == 4);
    // create's log line and read_world, from each process.
    int created = 0;
    for (const auto& line : m.services.log_lines(AURA_LOG_INFO))
      if (line.find("faulty monitor created") != std::string::npos && line.find("world is 12 bytes") != std::string::npos)
        ++created;
    CHECK(created == 2);
  }
}

TEST_CASE("an isolated call past its deadline kills the runner") {
  Isolated m("fixture_hang", {{"after_frames", 1}}, isolation(0.3));
  m.instance.start();
  CHECK(call_error(m.instance, 1).empty());
  const std::string error = call_error(m.instance, 2);
  CHECK(error.find("did not return within its deadline of 0.30 s") != std::string::npos);
  CHECK(error.find("was killed") != std::string::npos);
  CHECK(m.instance.isolation()->down);
  CHECK(call_error(m.instance, 3).empty());  // restarted
  CHECK(m.instance.isolation()->restarts == 1);
}

TEST_CASE("an isolated runner over its memory limit is killed") {
  auto iso = isolation();
  iso.memory_limit_mb = 160;
  Isolated m("fixture_leak", {{"after_frames", 100000}, {"leak_mb", 32}}, iso);
  m.instance.start();
  std::string error;
  int calls = 0;
  while (error.empty() && calls < 40) error = call_error(m.instance, static_cast<std::uint64_t>(++calls));
  CHECK(error.find("over its memory_limit_mb of 160.00") != std::string::npos);
  CHECK(calls >= 2);  // 32 MB a frame: at least a few frames fit
  CHECK(m.instance.isolation()->faults.size() == 1);
}

TEST_CASE("restarts wait for their backoff and stop at max_restarts") {
  SECTION("backoff") {
    Isolated m("fixture_segv", {{"after_frames", 0}}, isolation(5.0, 3, 600.0));
    m.instance.start();
    CHECK(call_error(m.instance, 1).find("SIGSEGV") != std::string::npos);
    CHECK(m.instance.isolation()->down);
    CHECK_FALSE(m.instance.isolation()->retry_due);
    CHECK(call_error(m.instance, 2).find("refused until its restart is due") != std::string::npos);
    CHECK(m.instance.isolation()->restarts == 0);
  }
  SECTION("limit") {
    Isolated m("fixture_segv", {{"after_frames", 0}}, isolation(5.0, 2, 0.0));
    m.instance.start();
    for (std::uint64_t seq = 1; seq <= 3; ++seq) CHECK(call_error(m.instance, seq).find("SIGSEGV") != std::string::npos);
    const auto state = m.instance.isolation();
    CHECK(state->restarts == 2);
    CHECK(state->faults.size() == 3);
    CHECK(state->gave_up);
    CHECK_FALSE(state->retry_due);
    CHECK(call_error(m.instance, 4).find("down for good after 3 faults (max_restarts 2)") != std::string::npos);
  }
}
