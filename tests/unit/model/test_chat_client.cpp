#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <future>
#include <thread>

#include <opencv2/core.hpp>

#include "aura/model/chat_client.hpp"
#include "aura/model/chat_request.hpp"
#include "aura/model/errors.hpp"
#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

using aura::model::ChatClient;
using aura::model::ChatRequest;
using aura::model::ErrorKind;
using aura::model::ModelError;
using aura::test::FakeOpenAIServer;
using aura::test::Reply;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

std::string simple_body() {
  json body = ChatRequest().system("sys").user("hello").body();
  body["model"] = "test-vlm";
  return body.dump();
}

ModelError error_of(const ChatClient& client, const std::string& body) {
  try {
    client.complete(body);
  } catch (const ModelError& error) {
    return error;
  }
  FAIL("expected a ModelError");
  return ModelError(ErrorKind::transport, "");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

TEST_CASE("the request reaches the server in the OpenAI shape, with the bearer key", "[model][client]") {
  aura::test::ScopedEnv key("AURA_TEST_MODEL_KEY", "test-key-123");
  FakeOpenAIServer server(FakeOpenAIServer::Options::expecting_key("test-key-123"));
  auto config = aura::test::local_endpoint(server.base_url());
  config.api_key_env = "AURA_TEST_MODEL_KEY";
  ChatClient client(config);

  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(40, 90, 200));
  json body = ChatRequest()
                  .system("You follow an SOP.")
                  .user("Two frames:")
                  .image(frame, {320, 80})
                  .image(frame, {160, 80})
                  .json_schema("state", json{{"type", "object"}, {"properties", json::object()},
                                             {"required", json::array()}, {"additionalProperties", false}})
                  .body();
  body["model"] = "test-vlm";
  const auto result = client.complete(body.dump());

  REQUIRE(server.request_count() == 1);
  const auto request = server.requests()[0];
  CHECK(request.shape_errors.empty());
  CHECK(request.method == "POST");
  CHECK(request.target == "/v1/chat/completions");
  CHECK(request.headers.at("authorization") == "Bearer test-key-123");
  CHECK(request.json == body);
  REQUIRE(request.images.size() == 2);
  CHECK(request.images[0] == std::pair<int, int>(320, 240));
  CHECK(request.images[1] == std::pair<int, int>(160, 120));
  CHECK(result.http_status == 200);
  CHECK(result.attempts == 1);
  CHECK(result.response.content == aura::test::canned_content(body));
  CHECK(result.response.usage.total_tokens > 0);
  CHECK(result.latency_ms > 0);
}

TEST_CASE("without a key variable set no Authorization header is sent", "[model][client]") {
  FakeOpenAIServer server;  // expects no Authorization header
  auto config = aura::test::local_endpoint(server.base_url());
  config.api_key_env = "AURA_TEST_MODEL_KEY_UNSET";
  ChatClient client(config);
  client.complete(simple_body());
  REQUIRE(server.request_count() == 1);
  CHECK(server.requests()[0].shape_errors.empty());
  CHECK(server.requests()[0].headers.count("authorization") == 0);
}

TEST_CASE("the server's shape check catches a malformed request", "[model][client]") {
  FakeOpenAIServer server;
  ChatClient client(aura::test::local_endpoint(server.base_url()));
  // A request built by hand with the flat (wrong) response_format form.
  const json body = {{"model", "m"}, {"messages", {{{"role", "user"}, {"content", "x"}}}},
                     {"response_format", {{"type", "json_schema"}, {"schema", json::object()}}}};
  const ModelError error = error_of(client, body.dump());
  CHECK(error.kind() == ErrorKind::http_status);
  CHECK(error.http_status() == 400);
  CHECK_THAT(error.what(), Catch::Contains("response_format is not the nested json_schema form"));
  CHECK_THAT(error.what(), Catch::Contains("not retried"));
  CHECK(server.request_count() == 1);
}

TEST_CASE("the server refuses a strict schema outside OpenAI's strict subset, as OpenAI does", "[model][client]") {
  FakeOpenAIServer server;
  ChatClient client(aura::test::local_endpoint(server.base_url()));
  // An optional property and a free-form object: fine for a lenient server, not for strict.
  const json schema = {{"type", "object"},
                       {"required", {"decision"}},
                       {"additionalProperties", false},
                       {"properties",
                        {{"decision", {{"type", "string"}}},
                         {"parameters", {{"type", {"object", "null"}}, {"additionalProperties", {{"type", "string"}}}}}}}};
  auto body_with = [&](bool strict) {
    json body = ChatRequest().user("x").json_schema("answer", schema, strict).body();
    body["model"] = "m";
    return body.dump();
  };
  const ModelError error = error_of(client, body_with(true));
  CHECK(error.http_status() == 400);
  CHECK_THAT(error.what(), Catch::Contains("strict schema /: required must list every property, missing 'parameters'"));
  CHECK_THAT(error.what(), Catch::Contains("strict schema /properties/parameters: additionalProperties must be false"));
  CHECK_NOTHROW(client.complete(body_with(false)));
  CHECK(server.request_count() == 2);
}

TEST_CASE("HTTPS: the server certificate is verified, against ca_file when given", "[model][client]") {
  aura::test::ScratchDir scratch;
  FakeOpenAIServer::Options options;
  options.tls = aura::test::make_self_signed_identity();
  const auto ca_file = scratch.path() / "local-ca.pem";
  std::ofstream(ca_file) << options.tls->certificate_pem;
  FakeOpenAIServer server(options);
  REQUIRE(server.base_url().rfind("https://127.0.0.1:", 0) == 0);

  auto config = aura::test::local_endpoint(server.base_url());
  config.ca_file = ca_file.string();
  const auto result = ChatClient(config).complete(simple_body());
  CHECK(result.http_status == 200);
  REQUIRE(server.request_count() == 1);
  CHECK(server.requests()[0].shape_errors.empty());

  config.ca_file.clear();  // the system store does not know the self-signed certificate
  const ModelError error = error_of(ChatClient(config), simple_body());
  CHECK(error.kind() == ErrorKind::transport);
  CHECK(error.attempts() == 1);  // a certificate problem is not retried
  CHECK_THAT(error.what(), Catch::Contains("not retried"));
  CHECK(server.request_count() == 1);
}

TEST_CASE("429 with Retry-After is retried after the advertised delay", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::http_status(429, R"({"error":{"message":"slow down"}})", "1"), Reply::canned()});
  ChatClient client(aura::test::local_endpoint(server.base_url()));
  const auto result = client.complete(simple_body());
  CHECK(result.attempts == 2);
  const auto requests = server.requests();
  REQUIRE(requests.size() == 2);
  // Honoured: the computed backoff would have been 10 ms.
  CHECK(std::chrono::duration<double>(requests[1].received - requests[0].received).count() >= 0.95);
}

TEST_CASE("5xx answers are retried with backoff until success", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::http_status(500, "oops"), Reply::http_status(503, "busy"), Reply::canned()});
  ChatClient client(aura::test::local_endpoint(server.base_url(), 3));
  const auto result = client.complete(simple_body());
  CHECK(result.attempts == 3);
  CHECK(result.http_status == 200);
  CHECK(server.request_count() == 3);
}

TEST_CASE("retries stop after max_retries with the last status in the error", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::http_status(503, "a"), Reply::http_status(502, "b"), Reply::http_status(503, "overloaded"),
                 Reply::canned()});
  ChatClient client(aura::test::local_endpoint(server.base_url(), 2));
  const ModelError error = error_of(client, simple_body());
  CHECK(error.kind() == ErrorKind::http_status);
  CHECK(error.http_status() == 503);
  CHECK(error.attempts() == 3);
  CHECK_THAT(error.what(), Catch::Contains("HTTP 503: overloaded") && Catch::Contains("gave up after 3 attempts"));
  CHECK(server.request_count() == 3);
}

TEST_CASE("other 4xx answers and malformed bodies are not retried", "[model][client]") {
  FakeOpenAIServer server;
  ChatClient client(aura::test::local_endpoint(server.base_url(), 3));

  server.script({Reply::http_status(404, R"({"error":{"message":"model not found"}})")});
  ModelError error = error_of(client, simple_body());
  CHECK(error.kind() == ErrorKind::http_status);
  CHECK(error.attempts() == 1);
  CHECK_THAT(error.what(), Catch::Contains("HTTP 404") && Catch::Contains("model not found"));

  server.script({Reply::malformed_json()});
  error = error_of(client, simple_body());
  CHECK(error.kind() == ErrorKind::bad_response);
  CHECK_THAT(error.what(), Catch::Contains("HTTP 200, response: the body is not valid JSON"));

  server.script({Reply::missing_choices()});
  error = error_of(client, simple_body());
  CHECK(error.kind() == ErrorKind::bad_response);
  CHECK_THAT(error.what(), Catch::Contains("/choices: missing"));
  CHECK(server.request_count() == 3);
}

TEST_CASE("a disconnect in the middle of the answer is retried", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::disconnect(), Reply::hang_up(), Reply::canned()});
  ChatClient client(aura::test::local_endpoint(server.base_url(), 2));
  const auto result = client.complete(simple_body());
  CHECK(result.attempts == 3);

  server.script({Reply::disconnect(), Reply::disconnect(), Reply::disconnect()});
  const ModelError error = error_of(client, simple_body());
  CHECK(error.kind() == ErrorKind::transport);
  CHECK(error.attempts() == 3);
  CHECK_THAT(error.what(), Catch::Contains("transport error"));
}

TEST_CASE("an answer slower than timeout_s is a timeout error", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::slow(5000ms), Reply::slow(5000ms)});
  auto config = aura::test::local_endpoint(server.base_url(), 1);
  config.timeout_s = 0.3;
  ChatClient client(config);
  const auto start = std::chrono::steady_clock::now();
  const ModelError error = error_of(client, simple_body());
  CHECK(seconds_since(start) < 4.0);  // two 0.3 s attempts, far from the 5 s answer
  CHECK(error.kind() == ErrorKind::timeout);
  CHECK(error.attempts() == 2);
  CHECK_THAT(error.what(), Catch::Contains("within timeout_s 0.3"));
}

TEST_CASE("nothing listening: connect errors are retried, then reported", "[model][client]") {
  ChatClient client(aura::test::local_endpoint("http://127.0.0.1:" + std::to_string(aura::test::closed_port()) + "/v1", 1));
  const ModelError error = error_of(client, simple_body());
  CHECK(error.kind() == ErrorKind::transport);
  CHECK(error.attempts() == 2);
  CHECK_THAT(error.what(), Catch::Contains("model endpoint \"default\" (http://127.0.0.1:"));
}

TEST_CASE("probe connects without sending a request, and says why it could not", "[model][client]") {
  FakeOpenAIServer server;
  CHECK_FALSE(ChatClient(aura::test::local_endpoint(server.base_url())).probe(1.0).has_value());
  CHECK(server.request_count() == 0);
  const auto failure =
      ChatClient(aura::test::local_endpoint("http://127.0.0.1:" + std::to_string(aura::test::closed_port()) + "/v1"))
          .probe(1.0);
  REQUIRE(failure.has_value());
  CHECK_THAT(*failure, Catch::Contains("connect"));
}

TEST_CASE("cancel ends an in-flight slow call quickly and refuses later calls", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::slow(10000ms)});
  auto config = aura::test::local_endpoint(server.base_url(), 3);
  config.timeout_s = 30;
  ChatClient client(config);
  const auto start = std::chrono::steady_clock::now();
  auto call = std::async(std::launch::async, [&] { return error_of(client, simple_body()); });
  while (server.request_count() == 0) std::this_thread::sleep_for(5ms);
  client.cancel();
  const ModelError error = call.get();
  CHECK(seconds_since(start) < 5.0);  // the server would answer after 10 s
  CHECK(error.kind() == ErrorKind::cancelled);
  CHECK(server.request_count() == 1);  // not retried

  const ModelError later = error_of(client, simple_body());
  CHECK(later.kind() == ErrorKind::cancelled);
  CHECK(server.request_count() == 1);
}

TEST_CASE("cancel interrupts a backoff wait", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::http_status(503, "busy", "30")});
  auto config = aura::test::local_endpoint(server.base_url(), 3);
  config.backoff_max_s = 60;
  ChatClient client(config);
  const auto start = std::chrono::steady_clock::now();
  auto call = std::async(std::launch::async, [&] { return error_of(client, simple_body()); });
  while (server.request_count() == 0) std::this_thread::sleep_for(5ms);
  std::this_thread::sleep_for(50ms);
  client.cancel();
  const ModelError error = call.get();
  CHECK(seconds_since(start) < 10.0);  // Retry-After asked for 30 s
  CHECK(error.kind() == ErrorKind::cancelled);
  CHECK_THAT(error.what(), Catch::Contains("while waiting to retry"));
}

TEST_CASE("several threads can use one client at once", "[model][client]") {
  FakeOpenAIServer server;
  server.script({Reply::slow(200ms), Reply::slow(200ms), Reply::slow(200ms), Reply::slow(200ms)});
  ChatClient client(aura::test::local_endpoint(server.base_url()));
  std::vector<std::future<std::string>> calls;
  for (int i = 0; i < 6; ++i) {
    calls.push_back(std::async(std::launch::async, [&client, i] {
      json body = ChatRequest().user("question " + std::to_string(i)).body();
      body["model"] = "test-vlm";
      return client.complete(body.dump()).response.content;
    }));
  }
  for (int i = 0; i < 6; ++i) {
    json body = ChatRequest().user("question " + std::to_string(i)).body();
    body["model"] = "test-vlm";
    CHECK(calls[static_cast<std::size_t>(i)].get() == aura::test::canned_content(body));
  }
  CHECK(server.request_count() == 6);
}

TEST_CASE("retry delays grow exponentially, are capped, jittered deterministically", "[model][client]") {
  aura::model::EndpointConfig config;
  config.backoff_initial_s = 0.5;
  config.backoff_max_s = 3.0;
  config.backoff_jitter = 0.2;
  config.jitter_seed = 9;
  std::vector<long long> delays;
  for (int retry = 1; retry <= 5; ++retry) delays.push_back(aura::model::retry_delay(config, retry, std::nullopt).count());
  const double nominal[] = {500, 1000, 2000, 3000, 3000};
  for (std::size_t i = 0; i < delays.size(); ++i) {
    CHECK(delays[i] <= nominal[i]);
    CHECK(delays[i] >= 0.8 * nominal[i] - 1);
    CHECK(aura::model::retry_delay(config, static_cast<int>(i) + 1, std::nullopt).count() == delays[i]);  // deterministic
  }
  config.jitter_seed = 10;
  bool any_different = false;
  for (int retry = 1; retry <= 5; ++retry)
    any_different = any_different || aura::model::retry_delay(config, retry, std::nullopt).count() != delays[retry - 1];
  CHECK(any_different);
  config.backoff_jitter = 0;
  CHECK(aura::model::retry_delay(config, 2, std::nullopt).count() == 1000);
  CHECK(aura::model::retry_delay(config, 1, 2.5).count() == 2500);  // Retry-After replaces the backoff
  CHECK(aura::model::retry_delay(config, 1, 120.0).count() == 3000);  // capped at backoff_max_s
}

TEST_CASE("Retry-After is read in seconds; dates and junk are ignored", "[model][client]") {
  CHECK(aura::model::parse_retry_after("3") == 3.0);
  CHECK(aura::model::parse_retry_after(" 1.5 ") == 1.5);
  CHECK_FALSE(aura::model::parse_retry_after("Wed, 21 Oct 2015 07:28:00 GMT").has_value());
  CHECK_FALSE(aura::model::parse_retry_after("-1").has_value());
  CHECK_FALSE(aura::model::parse_retry_after("").has_value());
  CHECK_FALSE(aura::model::parse_retry_after(".").has_value());
}
