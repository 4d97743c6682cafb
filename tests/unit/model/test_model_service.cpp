#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <filesystem>

#include <fstream>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "aura/model/chat_request.hpp"
#include "aura/model/codec.hpp"
#include "aura/model/errors.hpp"
#include "aura/model/model_service.hpp"
#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

using aura::model::CacheMode;
using aura::model::ChatRequest;
using aura::model::ErrorKind;
using aura::model::ModelError;
using aura::model::ModelService;
using aura::model::ModelServiceOptions;
using aura::test::FakeOpenAIServer;
using aura::test::Reply;
using nlohmann::json;

namespace {

std::map<std::string, aura::model::EndpointConfig> endpoints_for(const std::string& base_url, int max_retries = 2) {
  return {{"default", aura::test::local_endpoint(base_url, max_retries)}};
}

json image_request(int shade) {
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(shade, 128, 255 - shade));
  cv::circle(frame, {320, 240}, 60, cv::Scalar(0, 0, 0), -1);
  return ChatRequest()
      .system("You track the hand layup SOP.")
      .user("Current frame:")
      .image(frame, {320, 80})
      .json_schema("intent", json{{"type", "object"},
                                  {"properties", {{"next", {{"type", "string"}}}}},
                                  {"required", {"next"}},
                                  {"additionalProperties", false}})
      .body();
}

ModelError error_of(ModelService& service, const json& request) {
  try {
    service.chat(request);
  } catch (const ModelError& error) {
    return error;
  }
  FAIL("expected a ModelError");
  return ModelError(ErrorKind::transport, "");
}

std::vector<std::filesystem::path> files_in(const std::filesystem::path& directory) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("prepare sets the endpoint's model and fills temperature and max_tokens", "[model][service]") {
  auto endpoints = endpoints_for("http://127.0.0.1:9/v1");
  endpoints["default"].temperature = 0.3;
  endpoints["default"].max_tokens = 128;
  ModelService service(endpoints, {});
  const auto& endpoint = service.endpoints().at("default");
  json body = service.prepare(json{{"model", "plugin-choice"}, {"messages", {{{"role", "user"}, {"content", "x"}}}}}, endpoint);
  CHECK(body["model"] == "test-vlm");
  CHECK(body["temperature"] == 0.3);
  CHECK(body["max_tokens"] == 128);
  body = service.prepare(json{{"messages", {{{"role", "user"}, {"content", "x"}}}}, {"temperature", 1.0}, {"max_tokens", 9},
                              {"x-aura-endpoint", "default"}},
                         endpoint);
  CHECK(body["temperature"] == 1.0);
  CHECK(body["max_tokens"] == 9);
  CHECK_FALSE(body.contains("x-aura-endpoint"));
}

TEST_CASE("bad plugin requests are refused with the JSON pointer of the problem", "[model][service]") {
  ModelService service(endpoints_for("http://127.0.0.1:9/v1"), {});
  const auto message_of = [&](const json& request) {
    const ModelError error = error_of(service, request);
    CHECK(error.kind() == ErrorKind::invalid_request);
    return std::string(error.what());
  };
  CHECK_THAT(message_of(json::array()), Catch::Contains("model request: /: found an array, expected a JSON object"));
  CHECK_THAT(message_of(json::object()), Catch::Contains("/messages: missing"));
  CHECK_THAT(message_of(json{{"messages", json::array()}}), Catch::Contains("/messages: found an empty array"));
  CHECK_THAT(message_of(json{{"messages", {{{"role", "robot"}, {"content", "x"}}}}}),
             Catch::Contains("/messages/0/role: found \"robot\""));
  CHECK_THAT(message_of(json{{"messages", {{{"role", "user"}, {"content", {{{"type", "audio"}}}}}}}}),
             Catch::Contains("/messages/0/content/0/type: found \"audio\""));
  CHECK_THAT(message_of(json{{"messages", {{{"role", "user"}, {"content", "x"}}}}, {"stream", "yes"}}),
             Catch::Contains("/stream: found a string, expected a boolean"));
  CHECK_THAT(message_of(json{{"messages", {{{"role", "user"}, {"content", "x"}}}},
                             {"response_format", {{"type", "json_schema"}, {"schema", json::object()}}}}),
             Catch::Contains("/response_format/json_schema: expected the nested object"));
  const ModelError unknown = error_of(service, json{{"messages", {{{"role", "user"}, {"content", "x"}}}}, {"x-aura-endpoint", "vision"}});
  CHECK(unknown.kind() == ErrorKind::not_configured);
  CHECK_THAT(unknown.what(), Catch::Contains("no model endpoint \"vision\"") && Catch::Contains("configured: default"));
  CHECK(service.accounting().totals().failed == 8);
}

TEST_CASE("record then replay returns identical responses without the server", "[model][service]") {
  aura::test::ScratchDir scratch;
  const auto cache_dir = scratch.path() / "cache";
  const json first = image_request(10);
  const json second = image_request(200);
  json recorded_first, recorded_second;
  {
    FakeOpenAIServer server;
    ModelService recorder(endpoints_for(server.base_url()), ModelServiceOptions{CacheMode::record, cache_dir, {}});
    recorded_first = recorder.chat(first).response;
    recorded_second = recorder.chat(second).response;
    CHECK(server.request_count() == 2);
    CHECK(recorded_first != recorded_second);  // the canned answer depends on the image
    server.stop();
  }
  REQUIRE(files_in(cache_dir).size() == 2);

  // A different machine: the endpoint's URL points nowhere, the model name is the same.
  const std::string nowhere = "http://127.0.0.1:" + std::to_string(aura::test::closed_port()) + "/v1";
  ModelService replayer(endpoints_for(nowhere), ModelServiceOptions{CacheMode::replay, cache_dir, {}});
  const auto outcome = replayer.chat(first);
  CHECK(outcome.response == recorded_first);
  CHECK(outcome.response.dump() == recorded_first.dump());
  CHECK(outcome.record.cached);
  CHECK(outcome.record.attempts == 0);
  REQUIRE(outcome.record.recorded_latency_ms.has_value());
  CHECK(*outcome.record.recorded_latency_ms > 0);
  CHECK(replayer.chat(second).response == recorded_second);
  std::string text;
  CHECK(replayer.model_chat("intent", first.dump(), text) == aura::model::ChatStatus::ok);
  CHECK(json::parse(text) == recorded_first);
}

TEST_CASE("a replay miss names the key and the cache directory", "[model][service]") {
  aura::test::ScratchDir scratch;
  ModelService replayer(endpoints_for("http://127.0.0.1:9/v1"), ModelServiceOptions{CacheMode::replay, scratch.path(), {}});
  const json request = image_request(50);
  const std::string key = aura::model::request_key(replayer.prepare(request, replayer.endpoints().at("default")));
  const ModelError error = error_of(replayer, request);
  CHECK(error.kind() == ErrorKind::replay_miss);
  CHECK_THAT(error.what(), Catch::Contains(key) && Catch::Contains(scratch.path().string()));
  std::string response;
  CHECK(replayer.model_chat("intent", request.dump(), response) == aura::model::ChatStatus::replay_miss);
  const auto records = replayer.accounting().records();
  REQUIRE(records.size() == 2);
  CHECK(records[0].status == "replay_miss");
  CHECK(records[0].request_hash == key);
}

TEST_CASE("the cache key covers what changes the answer and nothing else", "[model][service]") {
  ModelService service(endpoints_for("http://127.0.0.1:9/v1"), {});
  const auto& endpoint = service.endpoints().at("default");
  const auto key_of = [&](const json& request) { return aura::model::request_key(service.prepare(request, endpoint)); };
  const json base = image_request(10);
  CHECK(key_of(base) == key_of(image_request(10)));
  CHECK(key_of(base) != key_of(image_request(11)));  // the image bytes
  json other = base;
  other["temperature"] = 0.5;
  CHECK(key_of(base) != key_of(other));
  other = base;
  other["response_format"]["json_schema"]["name"] = "other";
  CHECK(key_of(base) != key_of(other));
  other = base;
  other["temperature"] = 0;  // integer 0 and the endpoint's 0.0 are the same request
  CHECK(key_of(base) == key_of(other));
  // The host part of the URL is not in the key.
  auto elsewhere = endpoint;
  elsewhere.base_url = "https://models.example.com/v1";
  CHECK(aura::model::request_key(service.prepare(base, elsewhere)) == key_of(base));
  elsewhere.model = "another-model";
  CHECK(aura::model::request_key(service.prepare(base, elsewhere)) != key_of(base));
  // Key order in the plugin's JSON does not matter (canonical serialization).
  CHECK(aura::model::canonical_json(json::parse(R"({"b":1,"a":[2.0,{"d":1,"c":2}]})")) == R"({"a":[2,{"c":2,"d":1}],"b":1})");
}

TEST_CASE("cache files hold the request without image payloads, and the response", "[model][service]") {
  aura::test::ScratchDir scratch;
  FakeOpenAIServer server;
  ModelService service(endpoints_for(server.base_url()), ModelServiceOptions{CacheMode::record, scratch.path(), {}});
  const json request = image_request(77);
  const auto outcome = service.chat(request);
  const auto files = files_in(scratch.path());
  REQUIRE(files.size() == 1);
  CHECK(files[0].filename().string() == outcome.record.request_hash + ".json");
  const json file = json::parse(aura::test::read_text(files[0]));
  CHECK(file["format"] == "aura-model-cache/1");
  CHECK(file["key"] == outcome.record.request_hash);
  CHECK(file["endpoint"] == "default");
  CHECK(file["model"] == "test-vlm");
  CHECK(file["response"] == outcome.response);
  const std::string url = file["request"]["messages"][1]["content"][1]["image_url"]["url"];
  CHECK(url.rfind("sha256:", 0) == 0);
  const std::string original = request["messages"][1]["content"][1]["image_url"]["url"];
  CHECK(url == "sha256:" + aura::model::sha256_hex(original) + ";bytes=" + std::to_string(original.size()));
  CHECK(aura::test::read_text(files[0]).find("base64,") == std::string::npos);
}

TEST_CASE("replay-or-call answers hits from the cache and records misses", "[model][service]") {
  aura::test::ScratchDir scratch;
  FakeOpenAIServer server;
  ModelService service(endpoints_for(server.base_url()), ModelServiceOptions{CacheMode::replay_or_call, scratch.path(), {}});
  const auto miss = service.chat(image_request(1));
  CHECK_FALSE(miss.record.cached);
  const auto hit = service.chat(image_request(1));
  CHECK(hit.record.cached);
  CHECK(hit.response == miss.response);
  CHECK(server.request_count() == 1);
  CHECK(files_in(scratch.path()).size() == 1);
}

TEST_CASE("a corrupt cache file is an error naming the file", "[model][service]") {
  aura::test::ScratchDir scratch;
  ModelService service(endpoints_for("http://127.0.0.1:9/v1"), ModelServiceOptions{CacheMode::replay, scratch.path(), {}});
  const json request = image_request(3);
  const std::string key = aura::model::request_key(service.prepare(request, service.endpoints().at("default")));
  std::ofstream(scratch.path() / (key + ".json")) << "{\"format\": \"aura-model-cache/1\", \"key\": \"wrong\"}";
  const ModelError error = error_of(service, request);
  CHECK(error.kind() == ErrorKind::cache_io);
  CHECK_THAT(error.what(), Catch::Contains(key + ".json") && Catch::Contains("/key: does not match"));
}

TEST_CASE("a cache file with a duplicate key, or not a regular file, is refused by name", "[model][service]") {
  aura::test::ScratchDir scratch;
  ModelService service(endpoints_for("http://127.0.0.1:9/v1"), ModelServiceOptions{CacheMode::replay, scratch.path(), {}});
  const json request = image_request(3);
  const std::string key = aura::model::request_key(service.prepare(request, service.endpoints().at("default")));
  const auto file = scratch.path() / (key + ".json");
  std::ofstream(file) << "{\"format\": \"aura-model-cache/1\", \"key\": \"" << key
                      << "\", \"response\": {}, \"response\": {}}";
  ModelError error = error_of(service, request);
  CHECK(error.kind() == ErrorKind::cache_io);
  CHECK_THAT(error.what(), Catch::Contains(key + ".json") && Catch::Contains("duplicate key \"response\""));
  std::filesystem::remove(file);
  REQUIRE(::mkfifo(file.c_str(), 0600) == 0);
  error = error_of(service, request);  // returns at once: a FIFO is never opened for reading
  CHECK_THAT(error.what(), Catch::Contains("a FIFO, expected a regular file"));
}

TEST_CASE("a cache mode without a directory is refused", "[model][service]") {
  CHECK_THROWS_WITH(ModelService(endpoints_for("http://127.0.0.1:9/v1"), ModelServiceOptions{CacheMode::record, {}, {}}),
                    Catch::Contains("needs a cache directory"));
  CHECK(aura::model::parse_cache_mode("replay-or-call") == CacheMode::replay_or_call);
  CHECK_FALSE(aura::model::parse_cache_mode("replay_or_call").has_value());
  CHECK(std::string(aura::model::to_string(CacheMode::replay_or_call)) == "replay-or-call");
}

TEST_CASE("every call is accounted, in memory and as JSON lines", "[model][service]") {
  aura::test::ScratchDir scratch;
  FakeOpenAIServer server;
  server.script({Reply::http_status(500, "x"), Reply::canned(), Reply::http_status(400, "bad")});
  const auto jsonl = scratch.path() / "logs" / "model_calls.jsonl";
  ModelService service(endpoints_for(server.base_url()),
                       ModelServiceOptions{CacheMode::replay_or_call, scratch.path() / "cache", jsonl});
  const auto ok = service.chat(image_request(5));
  CHECK(error_of(service, image_request(6)).kind() == ErrorKind::http_status);
  const auto cached = service.chat(image_request(5));
  const auto records = service.accounting().records();
  REQUIRE(records.size() == 3);
  CHECK(records[0].seq == 1);
  CHECK(records[0].status == "ok");
  CHECK(records[0].attempts == 2);
  CHECK(records[0].http_status == 200);
  CHECK(records[0].usage.total_tokens == ok.response["usage"]["total_tokens"].get<long long>());
  CHECK(records[0].endpoint == "default");
  CHECK(records[0].model == "test-vlm");
  CHECK(records[1].status == "http_status");
  CHECK(records[1].http_status == 400);
  CHECK(records[2].cached);
  CHECK(records[2].request_hash == records[0].request_hash);
  const auto totals = service.accounting().totals();
  CHECK(totals.calls == 3);
  CHECK(totals.cached == 1);
  CHECK(totals.failed == 1);
  CHECK(totals.total_tokens == 2 * records[0].usage.total_tokens);

  std::istringstream lines(aura::test::read_text(jsonl));
  std::vector<json> logged;
  for (std::string line; std::getline(lines, line);) logged.push_back(json::parse(line));
  REQUIRE(logged.size() == 3);
  CHECK(logged[0] == aura::model::to_json(records[0]));
  CHECK(logged[2]["cached"] == true);
}

TEST_CASE("the API key never appears in errors, logs, accounting or cache files", "[model][service]") {
  const std::string secret = "sk-aura-SECRET-5f2b9c";
  aura::test::ScopedEnv key("AURA_TEST_SECRET_KEY", secret);
  aura::test::ScratchDir scratch;
  aura::test::LogCapture logs;
  FakeOpenAIServer server(FakeOpenAIServer::Options::expecting_key(secret));
  auto endpoints = endpoints_for(server.base_url(), 1);
  endpoints["default"].api_key_env = "AURA_TEST_SECRET_KEY";
  const auto jsonl = scratch.path() / "calls.jsonl";
  ModelService service(endpoints, ModelServiceOptions{CacheMode::record, scratch.path() / "cache", jsonl});

  std::vector<std::string> texts;
  CHECK(service.chat(image_request(9)).record.status == "ok");
  // A hostile server that echoes the Authorization header in its error body.
  server.script({Reply::echo_authorization()});
  ModelError error = error_of(service, image_request(10));
  CHECK(error.kind() == ErrorKind::http_status);
  CHECK_THAT(error.what(), Catch::Contains("Bearer ***") && Catch::Contains("was refused"));
  texts.push_back(error.what());
  // Retried failures that get logged.
  server.script({Reply::http_status(503, "busy"), Reply::disconnect()});
  texts.push_back(error_of(service, image_request(11)).what());
  server.script({Reply::malformed_json()});
  texts.push_back(error_of(service, image_request(12)).what());
  std::string response;
  server.script({Reply::echo_authorization()});
  CHECK(service.model_chat("intent", image_request(13).dump(), response) == aura::model::ChatStatus::failed);
  server.stop();
  texts.push_back(error_of(service, image_request(14)).what());

  texts.push_back(logs.text());
  texts.push_back(aura::test::read_text(jsonl));
  for (const auto& file : files_in(scratch.path() / "cache")) texts.push_back(aura::test::read_text(file));
  CHECK_THAT(logs.text(), Catch::Contains("retrying in"));  // the log was captured
  for (const auto& text : texts) CHECK(text.find(secret) == std::string::npos);
  // The server did receive the key: it is sent, only never shown.
  CHECK(server.requests().at(0).headers.at("authorization") == "Bearer " + secret);
}

TEST_CASE("model_chat maps errors to statuses and shutdown cancels", "[model][service]") {
  FakeOpenAIServer server;
  ModelService service(endpoints_for(server.base_url()), {});
  std::string response;
  CHECK(service.model_chat("p", "{not json", response) == aura::model::ChatStatus::invalid_request);
  CHECK(service.model_chat("p", R"({"messages": []})", response) == aura::model::ChatStatus::invalid_request);
  CHECK(service.model_chat("p", R"({"messages": [{"role": "user", "content": "x"}], "x-aura-endpoint": "none"})", response) ==
        aura::model::ChatStatus::not_configured);
  CHECK(service.model_chat("p", R"({"messages": [{"role": "user", "content": "hi"}]})", response) == aura::model::ChatStatus::ok);
  CHECK(json::parse(response)["choices"][0]["message"]["content"].is_string());
  service.shutdown();
  CHECK(service.model_chat("p", R"({"messages": [{"role": "user", "content": "hi"}]})", response) == aura::model::ChatStatus::cancelled);
  CHECK(server.request_count() == 1);
}

TEST_CASE("an endpoint that did not answer is not called again until its cooldown ends", "[model][service]") {
  FakeOpenAIServer server;
  auto endpoints = endpoints_for(server.base_url(), 0);
  endpoints.at("default").unreachable_cooldown_s = 0.3;
  ModelService service(endpoints, {});
  const json request = ChatRequest().user("hi").body();

  server.script({Reply::hang_up()});
  CHECK(error_of(service, request).kind() == ErrorKind::transport);
  CHECK(server.request_count() == 1);

  const ModelError fast = error_of(service, request);
  CHECK(fast.kind() == ErrorKind::unreachable);
  CHECK_THAT(fast.what(), Catch::Contains("\"default\" is unreachable") && Catch::Contains("unreachable_cooldown_s"));
  CHECK(server.request_count() == 1);  // failed without a call
  std::string response;
  CHECK(service.model_chat("p", request.dump(), response) == aura::model::ChatStatus::failed);
  CHECK(server.request_count() == 1);

  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  CHECK(service.chat(request).response["choices"][0]["message"]["content"].is_string());
  CHECK(server.request_count() == 2);
  const auto records = service.accounting().records();
  REQUIRE(records.size() == 4);
  CHECK(records[0].status == "transport");
  CHECK(records[1].status == "unreachable");
  CHECK(records[2].status == "unreachable");
  CHECK(records[3].status == "ok");
}

TEST_CASE("a cooldown of 0 tries an unreachable endpoint every time; HTTP errors start no cooldown", "[model][service]") {
  FakeOpenAIServer server;
  auto endpoints = endpoints_for(server.base_url(), 0);
  endpoints.at("default").unreachable_cooldown_s = 0;
  ModelService service(endpoints, {});
  const json request = ChatRequest().user("hi").body();
  server.script({Reply::hang_up(), Reply::hang_up()});
  CHECK(error_of(service, request).kind() == ErrorKind::transport);
  CHECK(error_of(service, request).kind() == ErrorKind::transport);
  CHECK(server.request_count() == 2);

  ModelService answering(endpoints_for(server.base_url(), 0), {});
  server.script({Reply::http_status(503, "overloaded")});
  CHECK(error_of(answering, request).kind() == ErrorKind::http_status);
  CHECK(answering.chat(request).record.status == "ok");
}
