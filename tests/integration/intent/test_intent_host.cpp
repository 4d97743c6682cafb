// aura-host with the intent monitor on a generated hand_layup episode: the answers of a
// local OpenAI-compatible server are recorded into the model cache (--model-cache-mode
// record), then the same run replays them with the endpoint pointing at a closed port and
// writes the same intent.jsonl (but for each call's wall-clock latency), decisions and
// evidence.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "../../unit/model/fake_openai_server.hpp"
#include "aura/task/loader.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& exe, const std::string& arguments, const fs::path& log) {
  const std::string command = "'" + exe + "' " + arguments + " >'" + log.string() + "' 2>&1";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

fs::path make_episode(const fs::path& dir) {
  const fs::path ep = dir / "ep01";
  fs::create_directories(ep);
  cv::VideoWriter writer((ep / "workspace.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         10, cv::Size(64, 48));
  REQUIRE(writer.isOpened());
  for (int i = 0; i < 80; ++i) {
    cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(40, 40 + i, 40));
    cv::rectangle(frame, {i % 50, 10}, {i % 50 + 12, 30}, cv::Scalar(250, 250, 250), -1);
    writer.write(frame);
  }
  writer.release();
  std::ofstream(ep / "annotations.json") << R"({"duration": 8.0, "interventions": [],
    "steps": [{"step": "place_cup_on_scale", "start": 0.0, "end": 3.0}, {"step": "add_resin", "start": 3.0, "end": 6.0}],
    "state_keyframes": [{"t": 0.0, "state": {"resin_added": false}}, {"t": 5.0, "state": {"resin_added": true}}]})";
  return ep;
}

std::string completion(const json& content) {
  return json{{"choices", {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content.dump()}}},
                            {"finish_reason", "stop"}}}}}
      .dump();
}

// The answer after `done` DAG steps.
json answer(const json& dag, int done) {
  json steps = json::object();
  int i = 0;
  for (const auto& node : dag["nodes"]) {
    steps[node["id"].get<std::string>()] = i < done ? "completed" : i == done ? "in_progress" : "pending";
    ++i;
  }
  return {{"steps", steps}, {"current_action", dag["nodes"][done]["id"]}, {"next_action", dag["nodes"][done + 1]["id"]},
          {"next_action_confidence", 0.9}, {"state", {{"resin_added", done >= 3}}}, {"reasoning", "test"}};
}

std::vector<json> records(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    json r = json::parse(line);
    r.erase("latency_s");
    out.push_back(r);
  }
  return out;
}

}  // namespace

TEST_CASE("aura-host with the intent monitor: record the model's answers, then replay them without the model") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path());
  const json dag = aura::task::load_task(kTask).dag_json;
  aura::test::FakeOpenAIServer server;
  std::vector<aura::test::Reply> replies;
  for (int i = 1; i <= 4; ++i) replies.push_back(aura::test::Reply::http_status(200, completion(answer(dag, i))));
  server.script(replies);

  const auto args = [&](const std::string& base_url, const std::string& mode, const fs::path& out) {
    return "--task '" + kTask.string() + "' --source '" + ep.string() + "' --offline blocking --mode bt-only --out '" +
           out.string() + "' --set workflow_config.monitors.intent.enabled=true " +
           "--set workflow_config.monitors.perception.enabled=false " +
           "--set workflow_config.monitors.intent.config.window=2 " +
           "--set model_endpoints.default.base_url=" + base_url + " --set model_endpoints.default.max_retries=0 " +
           "--model-cache '" + (dir.path() / "cache").string() + "' --model-cache-mode " + mode;
  };
  const fs::path rec = dir.path() / "rec", rep = dir.path() / "rep";
  const int recorded = run(AURA_HOST_EXE, args(server.base_url(), "record", rec), dir.path() / "rec.log");
  INFO(slurp(dir.path() / "rec.log"));
  REQUIRE(recorded == 0);
  const auto requests = server.requests();
  REQUIRE(requests.size() == 4);  // every 2 s over 8 s: t = 0, 2, 4, 6
  for (const auto& r : requests) CHECK(r.shape_errors.empty());
  CHECK(requests[1].images.size() == 2);  // window = 2

  const auto a = records(rec / "intent.jsonl");
  REQUIRE(a.size() == 4);
  CHECK(a[0]["t"] == 0.0);
  CHECK(a[3]["t"] == 6.0);
  CHECK(a[3]["steps"]["weigh_mixture"] == "in_progress");
  CHECK_FALSE(a[3].contains("error"));
  CHECK(slurp(rec / "evidence.jsonl").find("\"source\":\"intent\"") != std::string::npos);

  const int replayed = run(AURA_HOST_EXE, args("http://127.0.0.1:9/v1", "replay", rep), dir.path() / "rep.log");
  INFO(slurp(dir.path() / "rep.log"));
  REQUIRE(replayed == 0);
  CHECK(server.requests().size() == 4);  // nothing new reached the server
  CHECK(records(rep / "intent.jsonl") == a);
  CHECK(slurp(rep / "decisions.jsonl") == slurp(rec / "decisions.jsonl"));
  CHECK(slurp(rep / "evidence.jsonl") == slurp(rec / "evidence.jsonl"));

  const int scored = run(AURA_EVAL_EXE,
                         "intent --gt '" + (ep / "annotations.json").string() + "' --pred '" +
                             (rep / "intent.jsonl").string() + "' --json",
                         dir.path() / "eval.log");
  INFO(slurp(dir.path() / "eval.log"));
  CHECK(scored == 0);
}
