// Streamed chat completions: the server-sent-events parser and the chunk assembler on
// hand-written streams, then ChatClient::complete_stream and ModelService against the local
// server's real event streams (split writes, cut streams, retries, record -> replay).
#include <catch2/catch.hpp>

#include <cstring>
#include <stdexcept>

#include "aura/model/chat_client.hpp"
#include "aura/model/chat_request.hpp"
#include "aura/model/chat_stream.hpp"
#include "aura/model/errors.hpp"
#include "aura/model/model_service.hpp"
#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

using aura::model::ChatClient;
using aura::model::ChatRequest;
using aura::model::ErrorKind;
using aura::model::ModelError;
using aura::model::SseParser;
using aura::model::StreamAssembler;
using aura::test::FakeOpenAIServer;
using aura::test::Reply;
using nlohmann::json;

namespace {

std::vector<std::string> events_of(const std::string& text, std::size_t piece) {
  SseParser parser;
  std::vector<std::string> out;
  for (std::size_t at = 0; at < text.size(); at += piece)
    parser.feed(std::string_view(text).substr(at, piece), [&](std::string_view data) { out.emplace_back(data); });
  return out;
}

std::string chunk(const std::string& content, const json& finish = nullptr) {
  return json{{"id", "c1"}, {"object", "chat.completion.chunk"}, {"model", "m"},
              {"choices", {{{"index", 0}, {"delta", {{"content", content}}}, {"finish_reason", finish}}}}}
      .dump();
}

// A 16 kHz mono 16-bit WAV of `samples` samples of a ramp.
std::vector<std::uint8_t> wav(std::size_t samples) {
  std::vector<std::uint8_t> out(44 + 2 * samples);
  const auto put32 = [&](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  std::memcpy(out.data(), "RIFF", 4);
  put32(4, static_cast<std::uint32_t>(36 + 2 * samples));
  std::memcpy(out.data() + 8, "WAVEfmt ", 8);
  put32(16, 16);
  out[20] = 1;
  out[22] = 1;
  put32(24, 16000);
  put32(28, 32000);
  out[32] = 2;
  out[34] = 16;
  std::memcpy(out.data() + 36, "data", 4);
  put32(40, static_cast<std::uint32_t>(2 * samples));
  for (std::size_t i = 0; i < samples; ++i) out[44 + 2 * i] = static_cast<std::uint8_t>(i);
  return out;
}

std::string stream_body(const std::string& text = "hello") {
  json body = ChatRequest().system("sys").user(text).stream().body();
  body["model"] = "test-vlm";
  return body.dump();
}

}  // namespace

TEST_CASE("SSE: events come out the same whatever the byte boundaries", "[model][stream]") {
  const std::string text =
      ": keep-alive\n\ndata: one\n\nevent: message\nid: 7\nretry: 100\ndata: two\ndata:  lines\n\n"
      "data\n\nid: no data here\n\ndata: crlf\r\n\r\ndata: cr\r\rdata: [DONE]\n\n";
  const std::vector<std::string> expected = {"one", "two\n lines", "", "crlf", "cr", "[DONE]"};
  for (std::size_t piece = 1; piece <= text.size(); ++piece) {
    INFO("piece size " << piece);
    CHECK(events_of(text, piece) == expected);
  }
  SseParser parser;
  int events = 0;
  parser.feed("data: unfinished", [&](std::string_view) { ++events; });
  CHECK(parser.mid_event());
  CHECK(events == 0);
}

TEST_CASE("stream assembly gives the non-streamed body; bad chunks name the chunk and field", "[model][stream]") {
  StreamAssembler assembler;
  CHECK_FALSE(assembler.add(json{{"choices", {{{"index", 0}, {"delta", {{"role", "assistant"}}}}}}}.dump()));
  CHECK(assembler.add(chunk("bring me ")) == std::optional<std::string>("bring me "));
  CHECK(assembler.add(chunk("the roller")) == std::optional<std::string>("the roller"));
  CHECK_FALSE(assembler.add(json{{"choices", {{{"index", 0}, {"delta", json::object()}, {"finish_reason", "stop"}}}}}.dump()));
  CHECK_FALSE(assembler.add(json{{"choices", json::array()}, {"usage", {{"prompt_tokens", 3}, {"completion_tokens", 2}}}}.dump()));
  CHECK_THROWS_WITH(assembler.response(), Catch::Contains("without \"data: [DONE]\""));
  CHECK_FALSE(assembler.add("[DONE]"));
  const auto response = assembler.response();
  CHECK(response.content == "bring me the roller");
  CHECK(response.finish_reason == "stop");
  CHECK(response.usage.total_tokens == 5);
  CHECK(response.body["model"] == "m");
  CHECK(response.body["object"] == "chat.completion");
  CHECK_THROWS_WITH(assembler.add(chunk("late")), Catch::Contains("stream chunk 7: /: found data after [DONE]"));

  const auto error_of = [](const std::string& data) {
    StreamAssembler a;
    try {
      a.add(data);
    } catch (const ModelError& e) {
      CHECK(e.kind() == ErrorKind::bad_response);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of("{\"choices\": [{\"delta\": {\"content\": \"x\""), Catch::Contains("stream chunk 1: /: not valid JSON"));
  CHECK_THAT(error_of("[1]"), Catch::Contains("found an array, expected a chat.completion.chunk object"));
  CHECK_THAT(error_of(R"({"error": {"message": "overloaded"}})"),
             Catch::Contains("/error: the endpoint reported an error mid-stream: overloaded"));
  CHECK_THAT(error_of(R"({"choices": [{"delta": {"content": 5}}]})"),
             Catch::Contains("/choices/0/delta/content: found a number, expected a string"));
  CHECK_THAT(error_of(R"({"choices": [{"finish_reason": 1}]})"), Catch::Contains("/choices/0/finish_reason: found a number"));
  CHECK_THAT(error_of(R"({"choices": {}})"), Catch::Contains("/choices: found an object, expected an array"));
  CHECK_THAT(error_of(R"({"usage": 3})"), Catch::Contains("/usage: found a number, expected an object"));
  // A second choice (n > 1) is not assembled into the first.
  StreamAssembler two;
  CHECK_FALSE(two.add(R"({"choices": [{"index": 1, "delta": {"content": "other"}}]})"));
}

TEST_CASE("a streamed call delivers the deltas in order as they arrive and assembles the plain answer", "[model][stream]") {
  FakeOpenAIServer::Options options;
  options.stream_delta_bytes = 3;
  FakeOpenAIServer server(options);
  ChatClient client(aura::test::local_endpoint(server.base_url()));
  json plain = ChatRequest().system("sys").user("hello").body();
  plain["model"] = "test-vlm";
  const auto unstreamed = client.complete(plain.dump());

  std::vector<std::string> deltas;
  const auto streamed = client.complete_stream(stream_body(), [&](std::string_view d) { deltas.emplace_back(d); });
  CHECK(streamed.streamed);
  CHECK(deltas.size() > 5);
  CHECK(deltas == streamed.deltas);
  std::string joined;
  for (const auto& d : deltas) joined += d;
  CHECK(joined == streamed.response.content);
  CHECK(streamed.response.finish_reason == "stop");
  CHECK(streamed.response.usage.reported);  // stream_options.include_usage
  // Same request content, so the same canned answer as the non-streamed call.
  CHECK(json::parse(streamed.response.content)["digest"] == json::parse(unstreamed.response.content)["digest"]);
  const auto requests = server.requests();
  REQUIRE(requests.size() == 2);
  CHECK(requests[1].json["stream"] == true);
  CHECK(requests[1].headers.at("accept").find("text/event-stream") != std::string::npos);
  CHECK(streamed.body_text.find("data: [DONE]") != std::string::npos);

  SECTION("split into 13-byte writes with pauses: the first delta comes well before the end") {
    server.script({Reply::stream_split(13, std::chrono::milliseconds(2))});
    std::vector<std::string> split;
    const auto result = client.complete_stream(stream_body(), [&](std::string_view d) { split.emplace_back(d); });
    CHECK(split == deltas);
    CHECK(result.response.content == streamed.response.content);
    REQUIRE(result.first_delta_ms);
    CHECK(*result.first_delta_ms < result.latency_ms - 20.0);
  }
  SECTION("an exception of the callback ends the call and propagates") {
    CHECK_THROWS_WITH(client.complete_stream(stream_body(), [](std::string_view) { throw std::runtime_error("stop here"); }),
                      "stop here");
  }
}

TEST_CASE("a stream cut mid-way is an error, not a partial answer; before any delta it is retried", "[model][stream]") {
  FakeOpenAIServer::Options options;
  options.stream_delta_bytes = 4;
  FakeOpenAIServer server(options);
  ChatClient client(aura::test::local_endpoint(server.base_url(), 2));

  server.script({Reply::stream_cut(2)});
  std::vector<std::string> seen;
  try {
    client.complete_stream(stream_body(), [&](std::string_view d) { seen.emplace_back(d); });
    FAIL("a cut stream must not succeed");
  } catch (const ModelError& e) {
    CHECK(e.kind() == ErrorKind::transport);
    CHECK_THAT(std::string(e.what()), Catch::Contains("the stream was cut after") && Catch::Contains("2 deltas") &&
                             Catch::Contains("not retried once deltas were delivered"));
    CHECK(e.attempts() == 1);
  }
  CHECK(seen.size() == 2);
  CHECK(server.request_count() == 1);

  server.script({Reply::stream_cut(0), Reply::http_status(503, "busy")});
  const auto retried = client.complete_stream(stream_body(), {});
  CHECK(retried.attempts == 3);
  CHECK(server.request_count() == 4);

  server.script({Reply::stream_without_done()});
  try {
    client.complete_stream(stream_body(), {});
    FAIL("a stream without [DONE] must not succeed");
  } catch (const ModelError& e) {
    CHECK(e.kind() == ErrorKind::bad_response);
    CHECK_THAT(std::string(e.what()), Catch::Contains("without \"data: [DONE]\"") && Catch::Contains("HTTP 200"));
  }
}

TEST_CASE("input_audio parts reach the server as WAV; a bad one is a 400 shape error", "[model][stream][audio]") {
  FakeOpenAIServer server;
  aura::model::ModelService service({{"default", aura::test::local_endpoint(server.base_url(), 0)}}, {});
  const json good = ChatRequest().system("Transcribe.").audio(wav(1600)).stream().body();
  CHECK(good["messages"][1]["content"][0]["type"] == "input_audio");
  CHECK(good["messages"][1]["content"][0]["input_audio"]["format"] == "wav");
  service.chat(good);
  REQUIRE(server.requests().size() == 1);
  CHECK(server.requests()[0].shape_errors.empty());
  REQUIRE(server.requests()[0].audio.size() == 1);
  CHECK(server.requests()[0].audio[0] == wav(1600));

  const std::vector<std::uint8_t> not_wav = {'O', 'g', 'g', 'S', 0, 0, 0, 0, 'x', 'x', 'x', 'x'};
  try {
    service.chat(ChatRequest().audio(not_wav).body());
    FAIL("a non-WAV audio part must be refused");
  } catch (const ModelError& e) {
    CHECK(e.kind() == ErrorKind::http_status);
    CHECK_THAT(std::string(e.what()), Catch::Contains("HTTP 400") && Catch::Contains("input_audio data is not base64 of a RIFF/WAVE file"));
  }
  json bad_base64 = good;
  bad_base64["messages"][1]["content"][0]["input_audio"]["data"] = "UklGR";
  CHECK_THROWS_WITH(service.chat(bad_base64), Catch::Contains("/messages/1/content/0/input_audio/data: found a string that is not padded standard base64"));
  json bad_format = good;
  bad_format["messages"][1]["content"][0]["input_audio"]["format"] = "flac";
  CHECK_THROWS_WITH(service.chat(bad_format), Catch::Contains("/input_audio/format: found \"flac\", expected \"wav\" or \"mp3\""));
}

TEST_CASE("a streamed call recorded in the cache replays the same deltas and answer with the server gone", "[model][stream][cache]") {
  aura::test::ScratchDir scratch;
  const auto cache = scratch.path() / "cache";
  FakeOpenAIServer::Options options;
  options.responder = [](const json&) { return std::string("bring me the roller, please"); };
  options.stream_delta_bytes = 4;
  auto server = std::make_unique<FakeOpenAIServer>(options);
  const json request = ChatRequest().system("Transcribe the command.").audio(wav(3200)).stream().body();

  std::vector<std::string> recorded_deltas;
  std::string recorded_text;
  {
    aura::model::ModelService recorder({{"default", aura::test::local_endpoint(server->base_url(), 0)}},
                                       {aura::model::CacheMode::record, cache, {}});
    const auto outcome = recorder.chat(request, [&](std::string_view d) { recorded_deltas.emplace_back(d); });
    recorded_text = outcome.response.dump();
    CHECK(outcome.response["choices"][0]["message"]["content"] == "bring me the roller, please");
    CHECK(outcome.record.streamed);
    CHECK(outcome.record.deltas == recorded_deltas.size());
    CHECK(outcome.record.first_delta_ms.has_value());
    const json file = json::parse(aura::test::read_text(recorder.cache().file_for(outcome.record.request_hash)));
    CHECK(file["stream"]["deltas"] == json(recorded_deltas));
    CHECK(file["request"]["messages"][1]["content"][0]["input_audio"]["data"].get<std::string>().rfind("sha256:", 0) == 0);
  }
  CHECK(recorded_deltas.size() >= 6);
  server->stop();
  server.reset();

  aura::model::ModelService replayer(
      {{"default", aura::test::local_endpoint("http://127.0.0.1:" + std::to_string(aura::test::closed_port()) + "/v1", 0)}},
      {aura::model::CacheMode::replay, cache, {}});
  std::vector<std::string> replayed;
  const auto outcome = replayer.chat(request, [&](std::string_view d) { replayed.emplace_back(d); });
  CHECK(replayed == recorded_deltas);
  CHECK(outcome.response.dump() == recorded_text);
  CHECK(outcome.record.cached);
  CHECK(outcome.record.streamed);
  CHECK(outcome.record.deltas == recorded_deltas.size());
  // The C ABI path gets the assembled answer from the same entry.
  std::string text;
  CHECK(replayer.model_chat("sound", request.dump(), text) == aura::model::ChatStatus::ok);
  CHECK(text == recorded_text);
  // The same request without "stream" is another key: a replay miss.
  json unstreamed = request;
  unstreamed.erase("stream");
  unstreamed.erase("stream_options");
  CHECK(replayer.model_chat("sound", unstreamed.dump(), text) == aura::model::ChatStatus::replay_miss);
}
