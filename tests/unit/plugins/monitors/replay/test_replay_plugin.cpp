// The replay plugin through the C ABI: it learns the run from host->read_run, replays
// step_state events from on_event with a delay, and writes intent.jsonl to the output dir.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/task/loader.hpp"
#include "temp_dir.hpp"

using nlohmann::json;

namespace {

std::string hand_layup_json() {
  return aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup"))
      .dump();
}

aura::plugin::Registry registry() {
  return aura::plugin::Registry(
      aura::plugin::SearchPath({{std::filesystem::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins", "--plugin-path"}}));
}

aura::plugin::FrameView frame(double t) {
  static const std::uint8_t pixels[12] = {};
  aura::plugin::FrameView f;
  f.width = 2;
  f.height = 2;
  f.stride = 6;
  f.timestamp_ns = static_cast<std::int64_t>(t * 1e9 + 0.5);
  f.stream = "workspace";
  f.data = pixels;
  return f;
}

}  // namespace

TEST_CASE("replay plugin: step_state events come back as evidence after the delay, and in intent.jsonl") {
  aura::test::TempDir out;
  aura::plugin::DefaultHostServices services("{}", hand_layup_json());
  services.set_run(json{{"task_dir", AURA_SOURCE_DIR "/tasks/hand_layup"},
                        {"output_dir", out.path().string()},
                        {"clock", "blocking"},
                        {"source", {{"kind", "twin"}, {"location", "twin"}, {"annotations", nullptr}}}}
                       .dump());
  auto reg = registry();
  {
    aura::plugin::MonitorInstance replay(reg.load("replay"), "replay",
                                         {{"from", "events"}, {"delay_s", 1.0}, {"log", "replayed.jsonl"}}, services);
    replay.start();
    CHECK(replay.on_event(R"({"t": 2.0, "type": "utterance", "text": "hello"})"));  // ignored
    CHECK(replay.on_event(
        R"({"t": 2.0, "type": "step_state", "steps": {"start": "completed", "place_cup_on_scale": "completed",
            "add_resin": "in_progress"}, "state": {"resin_added": true}})"));
    replay.on_frame(frame(2.5));
    CHECK(services.evidence().empty());  // not yet: the delay is 1 s
    replay.on_frame(frame(3.0));
    REQUIRE(services.evidence().size() == 1);
    CHECK(services.evidence()[0].source == "replay");
    CHECK(services.evidence()[0].patch ==
          json::parse(R"({"steps": {"start": "completed", "place_cup_on_scale": "completed",
                                    "add_resin": "in_progress"}, "state": {"resin_added": true}})"));
    try {
      replay.on_event(R"({"t": 3.0, "type": "step_state", "steps": {"add_resin": "done"}})");
      FAIL("a bad status was accepted");
    } catch (const aura::plugin::PluginCallError& e) {
      CHECK(std::string(e.what()).find("replay: step_state event: /steps/add_resin: found string \"done\"") !=
            std::string::npos);
    }
    replay.stop();
  }
  std::ifstream log(out.path() / "replayed.jsonl");
  std::string line;
  REQUIRE(std::getline(log, line));
  const json record = json::parse(line);
  CHECK(record["t"] == 3.0);
  CHECK(record["source_t"] == 2.0);
  CHECK(record["current_action"] == "add_resin");
  CHECK(record["next_action"] == "add_hardener");
  CHECK_FALSE(std::getline(log, line));
}

TEST_CASE("replay plugin: without a run (aura-host --check) the default config loads; a missing file does not") {
  aura::plugin::DefaultHostServices services("{}", hand_layup_json());
  auto reg = registry();
  CHECK_NOTHROW(aura::plugin::MonitorInstance(reg.load("replay"), "replay", json::object(), services));
  try {
    aura::plugin::MonitorInstance(reg.load("replay"), "replay", {{"annotations", "episodes/x/annotations.json"}},
                                  services);
    FAIL("a missing annotations file was accepted");
  } catch (const aura::plugin::PluginError& e) {
    const std::string what = e.what();
    CHECK(what.find("create failed with AURA_INVALID_ARGUMENT: replay: ") != std::string::npos);
    CHECK(what.find("tasks/hand_layup/episodes/x/annotations.json") != std::string::npos);
  }
}

// --intent noisy and a study's latency rows: the confidence the evidence claims, and a
// declared per-call latency in the capabilities (none of either unless configured).
TEST_CASE("replay plugin: a configured confidence goes with every belief; latency_s is declared") {
  aura::test::TempDir out;
  aura::plugin::DefaultHostServices services("{}", hand_layup_json());
  services.set_run(json{{"task_dir", AURA_SOURCE_DIR "/tasks/hand_layup"},
                        {"output_dir", out.path().string()},
                        {"clock", "blocking"},
                        {"source", {{"kind", "twin"}, {"location", "twin"}, {"annotations", nullptr}}}}
                       .dump());
  auto reg = registry();
  {
    aura::plugin::MonitorInstance plain(reg.load("replay"), "plain", {{"from", "events"}, {"log", ""}}, services);
    REQUIRE(plain.capabilities());
    CHECK_FALSE(plain.capabilities()->contains("latency_s"));
  }
  aura::plugin::MonitorInstance replay(reg.load("replay"), "replay",
                                       {{"from", "events"}, {"confidence", 0.8}, {"latency_s", 4.0}}, services);
  REQUIRE(replay.capabilities());
  CHECK((*replay.capabilities())["latency_s"] == 4.0);
  replay.start();
  CHECK(replay.on_event(R"({"t": 1.0, "type": "step_state", "steps": {"start": "completed"}})"));
  replay.on_frame(frame(1.0));
  REQUIRE(services.evidence().size() == 1);
  CHECK(services.evidence()[0].patch == json::parse(R"({"steps": {"start": "completed"}, "confidence": 0.8})"));
  replay.stop();
  std::ifstream log(out.path() / "intent.jsonl");
  std::string line;
  REQUIRE(std::getline(log, line));
  CHECK(json::parse(line)["confidence"] == 0.8);
  CHECK_THROWS(aura::plugin::MonitorInstance(reg.load("replay"), "bad", {{"confidence", 0.0}}, services));
}
