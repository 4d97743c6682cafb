// The observed_progress monitor's cost per frame at 640x360 (issue 24, target < 2 ms): the
// hand finder on a frame drawn like the hand-layup twin's (two tables, eight objects, one
// arm reaching to the cup and one at rest), then the inference with hand_layup's profile
// config; and the world read it does every world_every_s (a snapshot's JSON to WorldView).
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "aura/task/loader.hpp"
#include "auraplug/observed_progress/config.hpp"
#include "auraplug/observed_progress/hands.hpp"
#include "auraplug/observed_progress/progress.hpp"

namespace {

using namespace aura::observed_progress;

const nlohmann::json& read_task() {
  static const nlohmann::json t =
      aura::task::to_read_task_json(aura::task::load_task(std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup"));
  return t;
}

nlohmann::json profile_config() {
  for (const auto& m : read_task()["profile"]["workflow_config"]["monitors"])
    if (m["plugin"] == "observed_progress") return m["config"];
  return {};
}

cv::Scalar hsv(int h, int s, int v) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(h, s, v)), out;
  cv::cvtColor(px, out, cv::COLOR_HSV2BGR);
  const auto c = out.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

cv::Mat frame(int reach_y) {
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(60, 60, 60));
  cv::rectangle(img, {166, 198}, {374, 350}, hsv(15, 200, 150), cv::FILLED);
  cv::rectangle(img, {410, 26}, {490, 186}, hsv(15, 200, 150), cv::FILLED);
  cv::circle(img, {442, 150}, 10, hsv(55, 220, 220), cv::FILLED);
  cv::circle(img, {452, 106}, 10, hsv(65, 200, 190), cv::FILLED);
  cv::rectangle(img, {230, 262}, {318, 326}, hsv(100, 90, 170), cv::FILLED);
  cv::rectangle(img, {234, 222}, {266, 254}, hsv(110, 60, 60), cv::FILLED);
  cv::circle(img, {250, 238}, 9, hsv(0, 0, 235), cv::FILLED);
  cv::rectangle(img, {330, 298}, {370, 338}, hsv(25, 50, 235), cv::FILLED);
  cv::rectangle(img, {178, 320}, {218, 332}, hsv(140, 160, 160), cv::FILLED);
  const cv::Scalar skin = hsv(10, 100, 225);
  cv::line(img, {240, 359}, {250, reach_y}, skin, 20);
  cv::circle(img, {250, reach_y}, 14, skin, cv::FILLED);
  cv::line(img, {326, 359}, {326, 334}, skin, 20);
  cv::circle(img, {326, 334}, 14, skin, cv::FILLED);
  return img;
}

void BM_ObservedProgressFrame(benchmark::State& state) {
  const auto task = aura::support::TaskModel::from_read_task(read_task());
  nlohmann::json objects = nlohmann::json::object();
  for (const auto& o : read_task()["scene"]["objects"]) objects[o["id"].get<std::string>()] = o;
  const ProgressConfig config = parse_config(profile_config(), task, objects);
  std::set<std::string> writable;
  for (const auto& [id, v] : task.variables) writable.insert(id);
  ProgressTracker tracker(config, task, writable);
  HandFinder finder(config.hands);
  std::vector<cv::Mat> frames;
  for (int y = 330; y >= 240; y -= 10) frames.push_back(frame(y));
  double t = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto hands = finder.find(frames[i++ % frames.size()]);
    benchmark::DoNotOptimize(tracker.update(t, hands));
    t += 0.1;
  }
}
BENCHMARK(BM_ObservedProgressFrame)->Unit(benchmark::kMicrosecond);

void BM_ObservedProgressWorldRead(benchmark::State& state) {
  nlohmann::json snapshot = {{"objects", nlohmann::json::object()}, {"steps", nlohmann::json::object()}};
  for (const auto& o : read_task()["scene"]["objects"])
    snapshot["objects"][o["id"].get<std::string>()] = {{"class", o["class"]}, {"location", o["location"]}};
  for (const auto& s : read_task()["dag"]["nodes"]) snapshot["steps"][s["id"].get<std::string>()] = "pending";
  snapshot["extensions"]["x-perception"]["objects"]["resin_bottle"] = {{"centroid", {442.1, 150.3}}, {"visible", true}};
  snapshot["extensions"]["x-perception"]["objects"]["hardener_bottle"] = {{"centroid", {452.0, 106.2}}, {"visible", true}};
  const std::string text = snapshot.dump();
  for (auto _ : state) benchmark::DoNotOptimize(WorldView::from_snapshot(nlohmann::json::parse(text)));
}
BENCHMARK(BM_ObservedProgressWorldRead)->Unit(benchmark::kMicrosecond);

}  // namespace
