// No leak of the expert (paper §5.4) through the intent monitor: with previous_state
// ground_truth on the shipped hand-layup episode, the previous state in every prompt holds
// nothing the expert robot decided -- no robot_status, no variable a robot step sets, and
// the robot's steps never anything but pending -- though the calls cover the whole episode,
// the expert's interventions included. What is robot-derived is read from the task's
// twin.json here (by_skill steps and their "state"), not from the generator's own list.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "expert_fields.hpp"
#include "fake_openai_server.hpp"
#include "aura/model/model_service.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "model_host.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";
const fs::path kEpisode = kTask / "episodes" / "twin_seed7";

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

}  // namespace

TEST_CASE("intent plugin: the ground-truth previous state of the shipped episode carries nothing of the expert") {
  const aura::test::ExpertFields expert = aura::test::expert_fields(kTask / "twin.json");
  const std::set<std::string>& robot_steps = expert.steps;
  const std::set<std::string>& robot_variables = expert.variables;
  REQUIRE(robot_steps.count("consolidate_laminate"));
  REQUIRE(robot_variables.count("consolidated"));
  const json annotations = read_json(kEpisode / "annotations.json");
  const double duration = annotations["duration"];
  REQUIRE(annotations["interventions"].size() == 4);

  aura::test::FakeOpenAIServer server;
  aura::model::EndpointConfig endpoint;
  endpoint.name = "default";
  endpoint.base_url = server.base_url();
  endpoint.model = "intent-test-vlm";
  endpoint.max_retries = 0;
  aura::model::ModelService service({{"default", endpoint}}, {});
  aura::test::TempDir dir;
  aura::test::ModelHost host(service, kTask, dir.path(), kEpisode.string(), kEpisode / "annotations.json");
  const auto plugin = aura::plugin::load_plugin_library(
      fs::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_intent.so", "intent");
  int frames = 0;
  {
    aura::plugin::MonitorInstance monitor(plugin, "intent",
                                          {{"previous_state", "ground_truth"}, {"every_s", 2.0}, {"image_max_side", 32}},
                                          host);
    monitor.start();
    std::vector<std::uint8_t> pixels(64 * 48 * 3, 90);
    for (double t = 0.0; t < duration; t += 2.0, ++frames) {
      aura::plugin::FrameView view;
      view.width = 64;
      view.height = 48;
      view.stride = 64 * 3;
      view.timestamp_ns = static_cast<std::int64_t>(t * 1e9);
      view.sequence = static_cast<std::uint64_t>(frames);
      view.stream = "workspace";
      view.data = pixels.data();
      monitor.on_frame(view);
    }
    monitor.stop();
  }
  const auto requests = server.requests();
  REQUIRE(requests.size() == static_cast<std::size_t>(frames));
  int during_interventions = 0;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const double t = 2.0 * static_cast<double>(i);
    for (const auto& iv : annotations["interventions"])
      if (t >= iv["start"].get<double>() && t < iv["end"].get<double>()) ++during_interventions;
    const std::string prompt = requests[i].json["messages"][0]["content"];
    INFO("call at t = " << t << " s");
    REQUIRE(prompt.find("\"current_action\":") != std::string::npos);  // a previous state is there
    for (const auto& v : robot_variables) CHECK(prompt.find("\"" + v + "\":") == std::string::npos);
    for (const auto& s : robot_steps) {
      CHECK(prompt.find("\"" + s + "\":\"pending\"") != std::string::npos);
      CHECK(prompt.find("\"" + s + "\":\"in_progress\"") == std::string::npos);
      CHECK(prompt.find("\"" + s + "\":\"completed\"") == std::string::npos);
    }
  }
  CHECK(during_interventions > 30);  // the calls do cover the expert's runs
}
