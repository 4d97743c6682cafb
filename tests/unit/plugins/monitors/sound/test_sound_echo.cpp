// Echo suppression (issue #23): the robot's own speech, synthesised by its voice (espeak-ng
// through the library, aura_voice) into a WAV, fed back through the PocketSphinx sound
// monitor (the plugin, loaded as the host loads it) is not the person's utterance. The same
// WAV is recognised when suppression is off, so each case can fail. The host's clock is the
// test's (offline media time), so nothing depends on wall time.
#include <catch2/catch.hpp>

#include <filesystem>

#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "aura/task/loader.hpp"
#include "aura/voice/voice.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";

// Loaded once, never unloaded (PocketSphinx's grammar parser leaks: tests/support/lsan.supp).
std::shared_ptr<const aura::plugin::LoadedPlugin> plugin() {
  static const auto* loaded = new std::shared_ptr<const aura::plugin::LoadedPlugin>(aura::plugin::load_plugin_library(
      fs::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_sound.so", "sound"));
  return *loaded;
}

class ClockHost final : public aura::plugin::DefaultHostServices {
 public:
  explicit ClockHost(const fs::path& out)
      : DefaultHostServices("{}", aura::task::to_read_task_json(aura::task::load_task(kTask)).dump()) {
    set_run(json{{"task_dir", kTask.string()}, {"output_dir", out.string()}, {"clock", "blocking"},
                 {"source", {{"kind", "episode"}, {"location", out.string()}, {"annotations", nullptr}}}}
                .dump());
  }
  std::int64_t now_ns() override { return static_cast<std::int64_t>(now_s * 1e9); }
  double now_s = 10.0;
};

// The robot's voice, as the runtime's: espeak-ng's default voice and rate of docs/voice.md.
fs::path robot_says(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path wav = dir / (name + ".wav");
  aura::voice::write_wav(wav, aura::voice::synthesize(text, {"en-us", 160}));
  return wav;
}

struct Monitor {
  Monitor(ClockHost& host, const json& config) : instance(plugin(), "sound", config, host), host_(host) { instance.start(); }
  ~Monitor() { instance.stop(); }
  void event(const json& e) { instance.on_event(e.dump()); }
  void hear(const fs::path& wav) { event({{"type", "speech"}, {"wav", wav.string()}}); }
  // One frame: what was heard becomes one patch; returns its events (none: empty).
  std::vector<json> frame() {
    const std::size_t before = host_.evidence().size();
    std::vector<std::uint8_t> pixels(16 * 16 * 3, 0);
    aura::plugin::FrameView f;
    f.width = 16;
    f.height = 16;
    f.stride = 16 * 3;
    f.stream = "workspace";
    f.data = pixels.data();
    instance.on_frame(f);
    std::vector<json> out;
    for (std::size_t i = before; i < host_.evidence().size(); ++i) {
      last_patch = host_.evidence()[i].patch;
      if (last_patch.contains("events"))
        for (const auto& e : last_patch["events"]) out.push_back(e);
    }
    return out;
  }
  aura::plugin::MonitorInstance instance;
  json last_patch;

 private:
  ClockHost& host_;
};

const std::string kRobotLine = "the hardener bottle is already on the workplace";

}  // namespace

TEST_CASE("the robot's speech fed back to the microphone path is recognised with suppression off") {
  aura::test::TempDir dir;
  const fs::path wav = robot_says(dir.path(), "robot", kRobotLine);
  ClockHost host(dir.path());
  Monitor sound(host, {{"echo", {{"suppress", false}}}});
  sound.event({{"type", "robot_speech"}, {"text", kRobotLine}, {"kind", "speech"}});
  sound.hear(wav);
  const auto events = sound.frame();
  // PocketSphinx hears the robot's espeak-ng voice as the context statement it is.
  REQUIRE(events.size() == 1);
  CHECK(events[0]["type"] == "context_statement");
  CHECK(events[0]["text"] == kRobotLine);
  CHECK(events[0]["object"] == "hardener_bottle");
}

TEST_CASE("echo suppression: the gate drops what is heard while the robot speaks and in the tail after") {
  aura::test::TempDir dir;
  const fs::path wav = robot_says(dir.path(), "robot", kRobotLine);
  ClockHost host(dir.path());
  Monitor sound(host, {{"echo", {{"tail_s", 0.5}}}});
  sound.event({{"type", "robot_speech"}, {"text", kRobotLine}, {"kind", "speech"}});
  sound.hear(wav);  // while it speaks
  CHECK(sound.frame().empty());
  CHECK(sound.last_patch["extensions"]["sound"]["echoes_dropped"] == 1);
  host.now_s = 12.0;
  sound.event({{"type", "robot_speech_end"}, {"text", kRobotLine}});
  host.now_s = 12.3;  // within the tail
  sound.hear(robot_says(dir.path(), "person", "bring me the roller"));
  CHECK(sound.frame().empty());
  CHECK(sound.last_patch["extensions"]["sound"]["echoes_dropped"] == 2);
  host.now_s = 13.0;  // after it: the person is heard again
  sound.hear(dir.path() / "person.wav");
  const auto events = sound.frame();
  REQUIRE(events.size() == 1);
  CHECK(events[0]["skill"] == "move_roller_to_workplace");
}

TEST_CASE("echo suppression: the tag drops a late echo of the robot's words, never a short answer") {
  aura::test::TempDir dir;
  const fs::path echo = robot_says(dir.path(), "robot", kRobotLine);
  ClockHost host(dir.path());
  Monitor sound(host, {{"echo", {{"tail_s", 0.0}, {"window_s", 10.0}}}});
  const std::string question = "Should I bring the resin or the hardener?";
  sound.event({{"type", "robot_speech"}, {"text", kRobotLine}});
  sound.event({{"type", "robot_speech_end"}, {"text", kRobotLine}});
  sound.event({{"type", "robot_speech"}, {"text", question}, {"kind", "question"}});
  sound.event({{"type", "robot_speech_end"}, {"text", question}});
  host.now_s = 11.0;  // the gate is closed; the audio of the first line arrives late
  sound.hear(echo);
  CHECK(sound.frame().empty());
  CHECK(sound.last_patch["extensions"]["sound"]["echoes_dropped"] == 1);
  // The person's answer repeats two of the question's words: it is heard.
  sound.hear(robot_says(dir.path(), "answer", "the hardener"));
  const auto answer = sound.frame();
  REQUIRE(answer.size() == 1);
  CHECK(answer[0]["type"] == "utterance");
  CHECK(answer[0]["text"] == "the hardener");
  host.now_s = 30.0;  // past the window, the same words are the person's
  sound.hear(echo);
  CHECK(sound.frame().size() == 1);
}

TEST_CASE("typed text is never taken for an echo") {
  aura::test::TempDir dir;
  ClockHost host(dir.path());
  Monitor sound(host, json::object());
  sound.event({{"type", "robot_speech"}, {"text", kRobotLine}});
  sound.event({{"type", "typed_utterance"}, {"text", kRobotLine}, {"channel", "stdin"}});
  CHECK(sound.frame().size() == 1);
}
