// Frame sources over real encoded video (FFmpeg), image folders and episode folders.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aura/source/frame_source.hpp"
#include "aura/source/registry.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using aura::source::open_source;

namespace {

// Writes `frames` frames whose mean intensity encodes the index (i * 8).
void write_video(const fs::path& file, int frames, double fps) {
  cv::VideoWriter writer(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         fps, cv::Size(64, 48));
  REQUIRE(writer.isOpened());
  for (int i = 0; i < frames; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(i * 8)));
}

double mean_intensity(const cv::Mat& m) { return cv::mean(m)[0]; }

}  // namespace

TEST_CASE("a video file yields every frame with frame-index timestamps") {
  aura::test::TempDir dir;
  write_video(dir.path() / "clip.avi", 20, 10.0);
  auto source = open_source((dir.path() / "clip.avi").string());
  CHECK(source->info().kind == "video");
  CHECK(source->info().fps == Approx(10.0));
  REQUIRE(source->info().duration_s);
  CHECK(*source->info().duration_s == Approx(2.0));
  int n = 0;
  while (auto set = source->next()) {
    REQUIRE(set->frames.size() == 1);
    CHECK(set->t_ns == n * 100'000'000LL);
    CHECK(set->frames[0].sequence == static_cast<std::uint64_t>(n));
    CHECK(mean_intensity(set->frames[0].image) == Approx(n * 8).margin(3));
    ++n;
  }
  CHECK(n == 20);
}

TEST_CASE("an episode folder merges workspace, wrist and timed events") {
  aura::test::TempDir dir;
  write_video(dir.path() / "workspace.avi", 10, 10.0);  // ticks at 0.0 .. 0.9 s
  write_video(dir.path() / "wrist.avi", 5, 5.0);         // frames at 0.0, 0.2 .. 0.8 s
  {
    std::ofstream events(dir.path() / "events.jsonl");
    events << R"({"t": 0.55, "type": "utterance", "text": "bring the resin"})" << "\n\n"
           << R"({"t": 0.05, "type": "gesture", "gesture": "Thumb_Up"})" << "\n";
  }
  std::ofstream(dir.path() / "annotations.json") << "{}";
  auto source = open_source(dir.path().string());
  CHECK(source->info().kind == "episode");
  REQUIRE(source->info().annotations);

  std::vector<std::string> event_types;
  std::vector<std::uint64_t> wrist_sequence;
  std::vector<std::int64_t> event_tick;
  while (auto set = source->next()) {
    REQUIRE(set->frames.size() == 2);
    CHECK(set->frames[1].stream == "wrist");
    wrist_sequence.push_back(set->frames[1].sequence);
    for (const auto& e : set->events) {
      event_types.push_back(e["type"]);
      event_tick.push_back(set->t_ns);
    }
  }
  // The wrist frame shown at tick t is the last one at or before t.
  CHECK(wrist_sequence == std::vector<std::uint64_t>{0, 0, 1, 1, 2, 2, 3, 3, 4, 4});
  // Events come sorted by time, each at the first tick at or after it.
  CHECK(event_types == std::vector<std::string>{"gesture", "utterance"});
  CHECK(event_tick == std::vector<std::int64_t>{100'000'000, 600'000'000});
}

TEST_CASE("an image folder plays its images in name order at the configured rate") {
  aura::test::TempDir dir;
  for (int i : {2, 0, 1}) {
    cv::imwrite((dir.path() / ("frame_" + std::to_string(i) + ".png")).string(),
                cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(i * 50)));
  }
  std::ofstream(dir.path() / "notes.txt") << "ignored";
  aura::source::SourceOptions options;
  options.image_folder_fps = 4.0;
  auto source = open_source(dir.path().string(), options);
  std::vector<double> means;
  std::vector<std::int64_t> times;
  while (auto set = source->next()) {
    means.push_back(mean_intensity(set->frames[0].image));
    times.push_back(set->t_ns);
  }
  CHECK(means == std::vector<double>{0, 50, 100});
  CHECK(times == std::vector<std::int64_t>{0, 250'000'000, 500'000'000});
}

TEST_CASE("bad sources are refused with the path and the reason") {
  aura::test::TempDir dir;
  CHECK_THROWS_WITH(open_source((dir.path() / "missing.mp4").string()),
                    Catch::Contains("missing.mp4: no such file or directory"));
  std::ofstream(dir.path() / "garbage.mp4") << "this is not a video";
  CHECK_THROWS_WITH(open_source((dir.path() / "garbage.mp4").string()),
                    Catch::Contains("FFmpeg cannot open it"));
  fs::create_directories(dir.path() / "empty");
  CHECK_THROWS_WITH(open_source((dir.path() / "empty").string()), Catch::Contains("no images"));
  CHECK_THROWS_WITH(open_source("camera:x"), Catch::Contains("expected camera:N"));

  std::ofstream(dir.path() / "events.jsonl") << "{\"t\": 1}\n{\"type\": \"no time\"}\n";
  CHECK_THROWS_WITH(aura::source::read_events_jsonl(dir.path() / "events.jsonl"),
                    Catch::Contains("events.jsonl:2: expected an object with a numeric \"t\""));
}

TEST_CASE("the process registry opens the media kinds by scheme and anything else as a path") {
  const auto& registry = aura::source::process_registry();
  CHECK(registry.has("camera"));
  CHECK(registry.has("pattern"));
  CHECK_FALSE(registry.has("twin"));  // the host registers it, not this area
  auto pattern = open_source("pattern:32x24@10:1");
  CHECK(pattern->info().kind == "pattern");
  CHECK(pattern->info().fps == Approx(10.0));
  CHECK_THROWS_WITH(open_source("pattern"), Catch::Contains("expected pattern:WxH@FPS[:SECONDS]"));
  CHECK_THROWS_WITH(open_source("camera"), Catch::Contains("expected camera:N"));
  CHECK_THROWS_WITH(open_source("nowhere:at all"), Catch::Contains("nowhere:at all: no such file or directory"));
  aura::source::SourceRegistry local;
  CHECK_THROWS_WITH(local.add("a:b", aura::source::open_path), Catch::Contains("expected a non-empty name without ':'"));
  local.add("clip", aura::source::open_path);
  CHECK_THROWS_WITH(local.add("clip", aura::source::open_path), Catch::Contains("\"clip\" is registered twice"));
}
