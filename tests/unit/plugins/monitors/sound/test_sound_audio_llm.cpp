// The sound plugin with the audio_llm recognizer over a real socket: the plugin, a host
// whose model_chat is the real ModelService (libcurl, streaming), and the local
// OpenAI-compatible server of tests/unit/model, whose scripted model transcribes. The
// server checks the input_audio part (base64 of a RIFF/WAVE file) and answers the
// "stream": true request with server-sent events; the record/replay cache gives the same
// utterance event with the server gone; failures are logged with the endpoint's name.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "aura/model/model_service.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"
#include "auraplug/sound/audio_llm.hpp"
#include "aura/task/loader.hpp"
#include "fake_openai_server.hpp"
#include "model_host.hpp"
#include "model_test_support.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";

// Loaded once and never unloaded: PocketSphinx's grammar parser leaks (tests/support/lsan.supp
// names libsphinxbase), and LeakSanitizer can match that only while the module is mapped.
std::shared_ptr<const aura::plugin::LoadedPlugin> plugin() {
  static const auto* loaded = new std::shared_ptr<const aura::plugin::LoadedPlugin>(aura::plugin::load_plugin_library(
      fs::path(AURA_BINARY_DIR) / "lib" / "aura" / "plugins" / "aura_sound.so", "sound"));
  return *loaded;
}

aura::model::EndpointConfig endpoint(const std::string& base_url) {
  aura::model::EndpointConfig e;
  e.name = "audio";
  e.base_url = base_url;
  e.model = "test-audio-llm";
  e.max_retries = 0;
  e.timeout_s = 10.0;
  e.proxy = "";
  return e;
}

fs::path speak(const fs::path& dir, const std::string& text) {
  const fs::path wav = dir / "speech_1.wav";
  const std::string command = std::string("'") + AURA_ESPEAK_NG + "' -w '" + wav.string() + "' '" + text + "'";
  REQUIRE(std::system(command.c_str()) == 0);
  return wav;
}

std::string closed_url() { return "http://127.0.0.1:" + std::to_string(aura::test::closed_port()) + "/v1"; }

const json kConfig = {{"recognizer", {{"audio_llm", {{"endpoint", "audio"}, {"prompt", "Transcribe the command."}}}}}};

// One speech event, then one frame (the plugin writes what it heard once per cycle).
aura::plugin::DefaultHostServices& hear(aura::plugin::DefaultHostServices& host, const json& config) {
  aura::plugin::MonitorInstance monitor(plugin(), "sound", config, host);
  monitor.start();
  monitor.on_event(json{{"type", "speech"}, {"wav", "speech_1.wav"}}.dump());
  std::vector<std::uint8_t> pixels(16 * 16 * 3, 0);
  aura::plugin::FrameView frame;
  frame.width = 16;
  frame.height = 16;
  frame.stride = 16 * 3;
  frame.stream = "workspace";
  frame.data = pixels.data();
  monitor.on_frame(frame);
  monitor.stop();
  return host;
}

std::vector<json> utterances(const aura::plugin::DefaultHostServices& host) {
  std::vector<json> out;
  for (const auto& e : host.evidence())
    if (e.patch.contains("events"))
      for (const auto& event : e.patch["events"]) out.push_back(event);
  return out;
}

}  // namespace

TEST_CASE("audio_llm recognizer: the speech goes to the audio model streamed, the transcript maps to the skill") {
  aura::test::TempDir dir;
  speak(dir.path(), "bring me the roller");
  aura::test::FakeOpenAIServer::Options options;
  options.responder = [](const json&) { return std::string("Bring me the roller."); };
  options.stream_delta_bytes = 3;
  aura::test::FakeOpenAIServer server(options);
  const fs::path cache = dir.path() / "cache";

  std::vector<json> recorded;
  {
    aura::model::ModelService service({{"audio", endpoint(server.base_url())}}, {aura::model::CacheMode::record, cache, {}});
    aura::test::ModelHost host(service, kTask, dir.path() / "out", dir.path().string());
    recorded = utterances(hear(host, kConfig));
    REQUIRE(recorded.size() == 1);
    CHECK(recorded[0]["type"] == "utterance");
    CHECK(recorded[0]["text"] == "Bring me the roller.");
    CHECK(recorded[0]["skill"] == "move_roller_to_workplace");
    CHECK(recorded[0]["item"] == "roller");
    CHECK(recorded[0]["channel"] == "speech");

    const auto requests = server.requests();
    REQUIRE(requests.size() == 1);
    CHECK(requests[0].shape_errors.empty());
    const json& body = requests[0].json;
    CHECK(body["stream"] == true);
    CHECK(body["model"] == "test-audio-llm");
    CHECK_FALSE(body.contains("x-aura-endpoint"));
    CHECK(body["messages"][0]["content"] == "Transcribe the command.");
    // The WAV the server decoded: 16 kHz, mono, 16-bit PCM, about as long as the speech.
    REQUIRE(requests[0].audio.size() == 1);
    const auto& wav = requests[0].audio[0];
    REQUIRE(wav.size() > 44 + 16000);  // more than half a second
    std::uint32_t rate = 0;
    std::memcpy(&rate, wav.data() + 24, 4);
    CHECK(rate == 16000);
    CHECK(wav[22] == 1);   // channels
    CHECK(wav[34] == 16);  // bits
    const auto records = service.accounting().records();
    REQUIRE(records.size() == 1);
    CHECK(records[0].streamed);
    CHECK(records[0].deltas >= 5);  // "Bring me the roller." in 3-byte deltas
    CHECK(records[0].endpoint == "audio");
  }
  server.stop();

  SECTION("a replayed run gives the same event without the server") {
    aura::model::ModelService replay({{"audio", endpoint(closed_url())}}, {aura::model::CacheMode::replay, cache, {}});
    aura::test::ModelHost host(replay, kTask, dir.path() / "out", dir.path().string());
    const auto replayed = utterances(hear(host, kConfig));
    CHECK(replayed == recorded);
    REQUIRE(replay.accounting().records().size() == 1);
    CHECK(replay.accounting().records()[0].cached);
  }
  SECTION("a model error and a missing endpoint are logged with the endpoint name; the monitor goes on") {
    aura::model::ModelService service({{"audio", endpoint(closed_url())}}, {});
    aura::test::ModelHost host(service, kTask, dir.path() / "out", dir.path().string());
    CHECK(utterances(hear(host, kConfig)).empty());
    json other = kConfig;
    other["recognizer"]["audio_llm"]["endpoint"] = "nowhere";
    CHECK(utterances(hear(host, other)).empty());
    std::string warnings;
    for (const auto& line : host.log_lines(AURA_LOG_WARN)) warnings += line + "\n";
    INFO(warnings);
    CHECK(warnings.find("audio_llm recognizer, model endpoint \"audio\": model_chat failed") != std::string::npos);
    CHECK(warnings.find("audio_llm recognizer, model endpoint \"nowhere\": model_chat failed") != std::string::npos);
  }
}

TEST_CASE("audio_llm recognizer: config errors name the field") {
  using aura::sound::parse_recognizer;
  CHECK_FALSE(parse_recognizer(json::object()));
  CHECK_FALSE(parse_recognizer(json{{"recognizer", "pocketsphinx"}}));
  CHECK(parse_recognizer(kConfig)->endpoint == "audio");
  CHECK(parse_recognizer(json{{"recognizer", {{"audio_llm", {{"endpoint", "a"}}}}}})->prompt.find("transcribe") !=
        std::string::npos);
  CHECK_THROWS_WITH(parse_recognizer(json{{"recognizer", "whisper"}}),
                    Catch::Contains("config /recognizer: found \"whisper\", expected \"pocketsphinx\""));
  CHECK_THROWS_WITH(parse_recognizer(json{{"recognizer", {{"audio_llm", json::object()}}}}),
                    Catch::Contains("config /recognizer/audio_llm/endpoint: missing"));
  CHECK_THROWS_WITH(parse_recognizer(json{{"recognizer", {{"audio_llm", {{"endpoint", "a"}, {"prompt", 3}}}}}}),
                    Catch::Contains("config /recognizer/audio_llm/prompt: found 3, expected a non-empty string"));
  // The WAV sent is what the server-side check expects.
  const auto wav = aura::sound::encode_wav_16k({0, 1000, -1000, 32767});
  REQUIRE(wav.size() == 44 + 8);
  CHECK(std::memcmp(wav.data(), "RIFF", 4) == 0);
  CHECK(std::memcmp(wav.data() + 8, "WAVE", 4) == 0);
  const auto decoded = aura::sound::decode_wav_16k(std::vector<char>(wav.begin(), wav.end()), "encoded.wav");
  REQUIRE(decoded.size() >= 3);
  CHECK(std::vector<std::int16_t>(decoded.begin(), decoded.begin() + 3) == std::vector<std::int16_t>({0, 1000, -1000}));
}
