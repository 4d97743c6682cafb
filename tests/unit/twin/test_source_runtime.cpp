// The "twin" frame source through a source registry (as the composition root wires it), the
// feedback path (observe), and a generated episode read back by the episode source.
#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "aura/eval/track.hpp"
#include "aura/source/registry.hpp"
#include "aura/twin/episode.hpp"
#include "aura/twin/source.hpp"
#include "temp_dir.hpp"
#include "twin_fixture.hpp"

namespace fs = std::filesystem;

namespace {

int count_in(const cv::Mat& bgr, cv::Scalar lo, cv::Scalar hi) {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, lo, hi, mask);
  return cv::countNonZero(mask);
}

std::size_t hash_of(const cv::Mat& m) {
  return std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(m.data), m.total() * m.elemSize()));
}

// The media kinds and the twin, registered the way aura::host::register_sources does.
struct Sources : aura::source::SourceRegistry {
  Sources() {
    aura::source::register_media_sources(*this);
    aura::twin::register_twin_sources(*this);
  }
};

const aura::source::SourceRegistry& sources() {
  static const Sources registry;
  return registry;
}

}  // namespace

TEST_CASE("the \"twin\" scheme renders frames and events; the same seed gives identical frames") {
  aura::source::SourceOptions options;
  options.task = &aura::test::hand_layup();
  auto a = sources().open("twin:fps=2,robot=expert", options);
  auto b = sources().open("twin:fps=2,robot=expert", options);
  CHECK(a->info().kind == "twin");
  CHECK(a->info().fps == 2.0);
  std::size_t frames = 0, step_states = 0;
  std::int64_t last_t = -1;
  while (auto fa = a->next()) {
    auto fb = b->next();
    REQUIRE(fb);
    REQUIRE(fa->frames.size() == 1);
    CHECK(fa->t_ns > last_t);
    last_t = fa->t_ns;
    REQUIRE(hash_of(fa->frames[0].image) == hash_of(fb->frames[0].image));
    REQUIRE(nlohmann::json(fa->events) == nlohmann::json(fb->events));
    for (const auto& e : fa->events) step_states += e["type"] == "step_state";
    ++frames;
    REQUIRE(frames < 5000);
  }
  CHECK(frames > 100);
  CHECK(step_states >= 20);
  const auto gt = a->ground_truth();
  REQUIRE(gt);
  CHECK((*gt)["interventions"].size() == 4);
}

TEST_CASE("a registry knows the twin only once it is registered, and refuses a second registration") {
  aura::source::SourceRegistry media;
  aura::source::register_media_sources(media);
  CHECK(media.schemes() == std::vector<std::string>{"camera", "pattern"});
  aura::source::SourceOptions options;
  options.task = &aura::test::hand_layup();
  // Without the twin's scheme, "twin" is a path like any other name.
  CHECK_THROWS_WITH(media.open("twin:fps=2", options), Catch::Contains("twin:fps=2: no such file or directory"));
  aura::twin::register_twin_sources(media);
  CHECK(media.has("twin"));
  CHECK(media.open("twin:fps=2", options)->info().kind == "twin");
  CHECK_THROWS_WITH(aura::twin::register_twin_sources(media), Catch::Contains("\"twin\" is registered twice"));
}

TEST_CASE("observe(): a robot run seen by the runtime moves the twin's arm") {
  aura::source::SourceOptions options;
  options.task = &aura::test::hand_layup();
  auto source = sources().open("twin:fps=5", options);
  auto f0 = source->next();
  aura::source::RobotObservation o;
  o.t = 0.0;
  o.run = 1;
  o.skill = "move_roller_to_workplace";
  source->observe(o);
  std::optional<aura::source::FrameSet> later;
  for (int i = 0; i < 20; ++i) later = source->next();
  CHECK(hash_of(f0->frames[0].image) != hash_of(later->frames[0].image));
  auto& twin = dynamic_cast<aura::twin::TwinSource&>(*source).twin();
  CHECK(twin.scene().joints[0] > 0.3);  // swung towards the storage table (base angle ~1.45)
}

TEST_CASE("a generated episode reads back as an episode: video, annotations, events, joints") {
  aura::test::TempDir dir;
  aura::twin::TwinOptions options;
  options.fps = 2;
  options.seed = 7;
  const auto summary = aura::twin::generate_episode(aura::test::hand_layup(), dir.path() / "ep", options);
  CHECK(summary.interventions == 4);
  for (const char* f : {"workspace.mp4", "annotations.json", "events.jsonl", "joints.jsonl"})
    CHECK(fs::exists(dir.path() / "ep" / f));
  CHECK(fs::file_size(dir.path() / "ep" / "workspace.mp4") < 3'000'000);
  auto episode = sources().open((dir.path() / "ep").string(), {});
  CHECK(episode->info().kind == "episode");
  CHECK(episode->info().fps == Approx(2.0));
  REQUIRE(episode->info().annotations);
  const auto annotations = aura::eval::load_annotations(episode->info().annotations->string());
  CHECK(annotations.interventions.size() == 4);
  std::uint64_t frames = 0;
  std::size_t events = 0;
  while (auto f = episode->next()) {
    ++frames;
    events += f->events.size();
    if (frames == 10) {
      // Colours survive the codec well enough for perception's ranges.
      CHECK(count_in(f->frames[0].image, {50, 120, 100}, {70, 255, 255}) > 150);
    }
  }
  CHECK(frames == summary.frames);
  CHECK(events == summary.events);
}
