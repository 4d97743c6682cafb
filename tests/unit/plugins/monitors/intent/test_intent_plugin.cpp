// The intent plugin over a real socket: the plugin, a host whose model_chat is the real
// ModelService (libcurl), and the local OpenAI-compatible server of tests/unit/model. The
// server checks the request's shape and decodes its images; its scripted replies cover a
// valid answer, each class of malformed answer, a non-JSON answer and an HTTP error; the
// record/replay cache gives the same intent.jsonl with the server gone.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "fake_openai_server.hpp"
#include "aura/model/model_service.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "aura/task/loader.hpp"
#include "model_host.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";

aura::model::EndpointConfig endpoint(const std::string& base_url) {
  aura::model::EndpointConfig e;
  e.name = "default";
  e.base_url = base_url;
  e.model = "intent-test-vlm";
  e.max_retries = 0;
  e.timeout_s = 10.0;
  return e;
}

std::shared_ptr<const aura::plugin::LoadedPlugin> plugin() {
  return aura::plugin::load_plugin_library(fs::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_intent.so",
                                           "intent");
}

// A chat completion whose content is `content`.
std::string completion(const std::string& content) {
  return json{{"id", "x"}, {"object", "chat.completion"},
              {"choices", {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content}}},
                            {"finish_reason", "stop"}}}}}
      .dump();
}

json valid_answer(int done) {
  const auto task = aura::task::load_task(kTask);
  json steps = json::object();
  int i = 0;
  for (const auto& node : task.dag_json["nodes"]) {
    steps[node["id"].get<std::string>()] = i < done ? "completed" : i == done ? "in_progress" : "pending";
    ++i;
  }
  return {{"steps", steps}, {"current_action", task.dag_json["nodes"][done]["id"]},
          {"next_action", task.dag_json["nodes"][done + 1]["id"]}, {"next_action_confidence", 0.8},
          {"state", {{"resin_added", done > 2}}}, {"reasoning", "looks like it"}};
}

// A 64x48 frame, different for each index.
struct TestFrame {
  std::vector<std::uint8_t> pixels;
  aura::plugin::FrameView view;
};
TestFrame frame(int i) {
  TestFrame f;
  f.pixels.assign(64 * 48 * 3, static_cast<std::uint8_t>(20 * i));
  f.view.width = 64;
  f.view.height = 48;
  f.view.stride = 64 * 3;
  f.view.timestamp_ns = static_cast<std::int64_t>(i) * 2'000'000'000;
  f.view.sequence = static_cast<std::uint64_t>(i);
  f.view.stream = "workspace";
  f.view.data = f.pixels.data();
  return f;
}

std::vector<json> lines(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

// Runs `frames` calls of the monitor; returns the evidence and the intent.jsonl records.
struct Outcome {
  std::vector<aura::plugin::Evidence> evidence;
  std::vector<json> records;
};
Outcome run_monitor(aura::model::ModelService& service, const json& config, int frames, const fs::path& out,
                    const fs::path& annotations = {}, const std::string& world = "{}") {
  aura::test::ModelHost host(service, kTask, out, "ep", annotations);
  host.set_world(world);
  {
    aura::plugin::MonitorInstance monitor(plugin(), "intent", config, host);
    monitor.start();
    for (int i = 0; i < frames; ++i) {
      const TestFrame f = frame(i);
      monitor.on_frame(f.view);
    }
    monitor.stop();
  }
  return {host.evidence(), lines(out / config.value("log", std::string("intent.jsonl")))};
}

}  // namespace

TEST_CASE("intent plugin: the request carries the window, the anchor, the DAG, the schema and the previous state") {
  aura::test::TempDir dir;
  cv::imwrite((dir.path() / "anchor.png").string(), cv::Mat(30, 40, CV_8UC3, cv::Scalar(0, 128, 255)));
  aura::test::FakeOpenAIServer server;
  aura::model::ModelService service({{"default", endpoint(server.base_url())}}, {});
  server.script({aura::test::Reply::http_status(200, completion(valid_answer(3).dump())),
                 aura::test::Reply::http_status(200, completion(valid_answer(4).dump())),
                 aura::test::Reply::http_status(200, completion(valid_answer(5).dump()))});
  const json config = {{"window", 2}, {"anchor_image", (dir.path() / "anchor.png").string()},
                       {"previous_state", "self"}, {"image_max_side", 32}, {"endpoint", "default"},
                       {"include_perception", true}};
  const Outcome o = run_monitor(service, config, 3, dir.path() / "out", {},
                                R"({"objects": {"resin_bottle": {"location": "workplace"}}})");

  const auto requests = server.requests();
  REQUIRE(requests.size() == 3);
  for (const auto& r : requests) CHECK(r.shape_errors.empty());
  const json& last = requests[2].json;
  CHECK(last["model"] == "intent-test-vlm");
  CHECK_FALSE(last.contains("x-aura-endpoint"));  // consumed by the host
  CHECK(last["response_format"]["type"] == "json_schema");
  CHECK(last["response_format"]["json_schema"]["name"] == "intent_state");
  CHECK(last["response_format"]["json_schema"]["schema"]["properties"]["steps"]["required"].size() == 18);
  // Anchor + the last two frames, downscaled to 32 px on the long side.
  REQUIRE(requests[2].images.size() == 3);
  CHECK(requests[2].images[0] == std::make_pair(32, 24));
  CHECK(requests[2].images[1] == std::make_pair(32, 24));
  CHECK(requests[0].images.size() == 2);  // anchor + the one frame seen so far
  const std::string system = last["messages"][0]["content"];
  CHECK(system.find("- add_resin [resin_preparation]: Pour the measured amount of resin") != std::string::npos);
  CHECK(system.find("- layers_placed: integer in [0.0, 4.0]") != std::string::npos);
  CHECK(system.find("Composite hand layup of a four-ply fiberglass laminate") != std::string::npos);
  CHECK(system.find("Object locations from the perception monitor:\n- resin_bottle: \"workplace\"") !=
        std::string::npos);
  // self: the previous call's answer is in the prompt.
  CHECK(system.find("\"weigh_mixture\":\"in_progress\"") != std::string::npos);
  CHECK(requests[0].json["messages"][0]["content"].get<std::string>().find("\"add_resin\":\"pending\"") !=
        std::string::npos);

  REQUIRE(o.records.size() == 3);
  CHECK(o.records[2]["t"] == 4.0);
  CHECK(o.records[2]["images"].size() == 3);
  CHECK(o.records[2]["steps"]["mix_resin"] == "in_progress");
  CHECK(o.records[2]["current_action"] == "mix_resin");
  CHECK(o.records[2]["next_action"] == "place_sheet_1");
  CHECK(o.records[2]["parsed"] == valid_answer(5));
  CHECK(o.records[2]["prompt"] == system);
  CHECK(o.records[2]["latency_s"].get<double>() >= 0.0);
  REQUIRE(o.evidence.size() == 3);
  CHECK(o.evidence[2].patch["steps"]["mix_resin"] == "in_progress");
  CHECK(o.evidence[2].patch["state"]["predicted_next_action"] == "place_sheet_1");
}

TEST_CASE("intent plugin: malformed answers are rejected with a reason and the previous state is kept") {
  aura::test::TempDir dir;
  aura::test::FakeOpenAIServer server;
  aura::model::ModelService service({{"default", endpoint(server.base_url())}}, {});
  {
    aura::test::ModelHost host(service, kTask, dir.path(), "ep");
    aura::plugin::MonitorInstance monitor(plugin(), "intent", {{"every_n_frames", 15}}, host);
    CHECK(monitor.capabilities() == json::parse(R"({"slow": true, "streams": ["workspace"], "every_n_frames": 15,
                                                     "gate": "extensions.activity.active"})"));
  }
  json unknown_step = valid_answer(4);
  unknown_step["steps"]["mix_resinn"] = "completed";
  json impossible = valid_answer(4);
  impossible["steps"]["consolidate_laminate"] = "completed";
  json wrong_type = valid_answer(4);
  wrong_type["state"]["layers_placed"] = "two";
  server.script({aura::test::Reply::http_status(200, completion(valid_answer(3).dump())),
                 aura::test::Reply::http_status(200, completion(unknown_step.dump())),
                 aura::test::Reply::http_status(200, completion(impossible.dump())),
                 aura::test::Reply::http_status(200, completion(wrong_type.dump())),
                 aura::test::Reply::http_status(200, completion("the operator is pouring resin")),
                 aura::test::Reply::malformed_json(), aura::test::Reply::http_status(500, "overloaded")});
  const Outcome o = run_monitor(service, {{"previous_state", "none"}}, 7, dir.path());
  REQUIRE(o.records.size() == 7);
  const auto rejected = [&](int i) { return o.records[static_cast<std::size_t>(i)].value("rejected", json::array()); };
  CHECK(rejected(0).empty());
  CHECK(rejected(1) == json::array({"/steps/mix_resinn: unknown step (not in the task's DAG)"}));
  CHECK(rejected(2) ==
        json::array({"/steps/consolidate_laminate: completed while its dependency apply_resin_4 is pending"}));
  CHECK(o.records[2]["steps"]["consolidate_laminate"] == "pending");
  CHECK(rejected(3) == json::array({"/state/layers_placed: found string \"two\", expected integer"}));
  CHECK(o.records[4]["error"].get<std::string>().find("unusable answer") != std::string::npos);
  CHECK(o.records[5]["error"].get<std::string>().find("model call failed") != std::string::npos);  // bad HTTP body
  CHECK(o.records[6]["error"].get<std::string>().find("model call failed") != std::string::npos);
  for (int i = 4; i < 7; ++i) {  // nothing usable: the belief of call 3 stands
    CHECK(o.records[static_cast<std::size_t>(i)]["steps"] == o.records[3]["steps"]);
    CHECK(o.records[static_cast<std::size_t>(i)]["current_action"] == "weigh_mixture");
  }
  // Evidence only from calls with accepted parts, never the rejected ones.
  REQUIRE(o.evidence.size() == 4);
  CHECK_FALSE(o.evidence[1].patch["steps"].contains("mix_resinn"));
  CHECK_FALSE(o.evidence[2].patch["steps"].contains("consolidate_laminate"));
  CHECK_FALSE(o.evidence[3].patch["state"].contains("layers_placed"));
  // none: no previous state in any prompt.
  for (const auto& r : server.requests())
    CHECK(r.json["messages"][0]["content"].get<std::string>().find("(none given)") != std::string::npos);
}

TEST_CASE("intent plugin: ground_truth previous state comes from the annotations' keyframes") {
  aura::test::TempDir dir;
  const fs::path annotations = dir.path() / "annotations.json";
  std::ofstream(annotations) << R"({"duration": 10, "interventions": [],
    "steps": [{"step": "place_cup_on_scale", "start": 0, "end": 3}],
    "state_keyframes": [{"t": 0, "state": {"resin_added": false}}, {"t": 1.5, "state": {"layers_placed": 2}}]})";
  aura::test::FakeOpenAIServer server;
  aura::model::ModelService service({{"default", endpoint(server.base_url())}}, {});
  server.script({aura::test::Reply::http_status(200, completion(valid_answer(1).dump())),
                 aura::test::Reply::http_status(200, completion(valid_answer(1).dump()))});
  run_monitor(service, {{"previous_state", "ground_truth"}}, 2, dir.path() / "out", annotations);
  const auto requests = server.requests();
  REQUIRE(requests.size() == 2);
  const std::string second = requests[1].json["messages"][0]["content"];  // t = 2 s
  CHECK(second.find("\"place_cup_on_scale\":\"in_progress\"") != std::string::npos);
  CHECK(second.find("\"state\":{\"layers_placed\":2,\"resin_added\":false}") != std::string::npos);
}

TEST_CASE("intent plugin: recorded answers replay to the same intent.jsonl with the server gone") {
  aura::test::TempDir dir;
  const fs::path cache = dir.path() / "cache";
  json recorded_config = {{"window", 2}};
  std::vector<json> recorded;
  {
    aura::test::FakeOpenAIServer server;
    server.script({aura::test::Reply::http_status(200, completion(valid_answer(2).dump())),
                   aura::test::Reply::http_status(200, completion(valid_answer(3).dump())),
                   aura::test::Reply::http_status(200, completion(valid_answer(4).dump()))});
    aura::model::ModelService service({{"default", endpoint(server.base_url())}},
                                      {aura::model::CacheMode::record, cache, {}});
    recorded = run_monitor(service, recorded_config, 3, dir.path() / "rec").records;
  }
  aura::model::ModelService offline({{"default", endpoint("http://127.0.0.1:9/v1")}},
                                    {aura::model::CacheMode::replay, cache, {}});
  const auto replayed = run_monitor(offline, recorded_config, 3, dir.path() / "rep").records;
  REQUIRE(recorded.size() == 3);
  REQUIRE(replayed.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    json a = recorded[i], b = replayed[i];
    a.erase("latency_s");  // wall time of the call: the one field that differs
    b.erase("latency_s");
    CHECK(a == b);
    CHECK_FALSE(b.contains("error"));
  }
}

TEST_CASE("intent plugin: the task's prompts/intent.md is the template; config.prompt overrides it") {
  aura::test::TempDir dir;
  aura::test::FakeOpenAIServer server;
  aura::model::ModelService service({{"default", endpoint(server.base_url())}}, {});
  server.script({aura::test::Reply::http_status(200, completion(valid_answer(1).dump())),
                 aura::test::Reply::http_status(200, completion(valid_answer(1).dump()))});
  run_monitor(service, json::object(), 1, dir.path() / "a");
  REQUIRE(server.requests().size() == 1);
  const std::string task_prompt = server.requests()[0].json["messages"][0]["content"];
  CHECK(task_prompt.find("resin and hardener look alike") != std::string::npos);  // tasks/hand_layup/prompts/intent.md
  CHECK(task_prompt.find("- mix_resin [resin_preparation]") != std::string::npos);

  std::ofstream(dir.path() / "mine.md") << "Track {{task}}. Steps:\n{{steps}}Previous: {{previous_state}}";
  run_monitor(service, {{"prompt", (dir.path() / "mine.md").string()}, {"previous_state", "none"}}, 1,
              dir.path() / "b");
  REQUIRE(server.requests().size() == 2);
  const std::string mine = server.requests()[1].json["messages"][0]["content"];
  CHECK(mine.rfind("Track hand_layup. Steps:\n- start [resin_preparation]", 0) == 0);
  CHECK(mine.find("Previous: (none given)") != std::string::npos);

  std::ofstream(dir.path() / "typo.md") << "Track {{task}}.\nSteps: {{stpes}}";
  aura::test::ModelHost host(service, kTask, dir.path() / "c", "ep");
  try {
    aura::plugin::MonitorInstance monitor(plugin(), "intent", {{"prompt", (dir.path() / "typo.md").string()}}, host);
    FAIL("a template with an unknown placeholder was accepted");
  } catch (const aura::plugin::PluginError& e) {
    CHECK(std::string(e.what()).find("intent: " + (dir.path() / "typo.md").string() +
                                     ": line 2: unknown placeholder {{stpes}}") != std::string::npos);
  }
  std::ofstream(dir.path() / "latin1.md") << "Caf\xe9 {{task}}";
  try {
    aura::plugin::MonitorInstance monitor(plugin(), "intent", {{"prompt", (dir.path() / "latin1.md").string()}}, host);
    FAIL("a template that is not UTF-8 was accepted");
  } catch (const aura::plugin::PluginError& e) {
    CHECK(std::string(e.what()).find("latin1.md: the prompt template is not valid UTF-8") != std::string::npos);
  }
}
