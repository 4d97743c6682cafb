#include <catch2/catch.hpp>

#include "aura/model/chat_response.hpp"
#include "aura/model/errors.hpp"

using aura::model::ErrorKind;
using aura::model::ModelError;
using aura::model::parse_chat_response;

namespace {
std::string error_of(const std::string& body) {
  try {
    parse_chat_response(body);
  } catch (const ModelError& error) {
    CHECK(error.kind() == ErrorKind::bad_response);
    return error.what();
  }
  FAIL("expected a ModelError for " << body);
  return "";
}
}  // namespace

TEST_CASE("a chat completion yields content, finish reason and usage", "[model][response]") {
  const auto response = parse_chat_response(
      R"({"choices":[{"index":0,"message":{"role":"assistant","content":"{\"a\":1}"},"finish_reason":"stop"}],
          "usage":{"prompt_tokens":10,"completion_tokens":4,"total_tokens":14}})");
  CHECK(response.content == "{\"a\":1}");
  CHECK(response.finish_reason == "stop");
  CHECK(response.usage.reported);
  CHECK(response.usage.prompt_tokens == 10);
  CHECK(response.usage.completion_tokens == 4);
  CHECK(response.usage.total_tokens == 14);
  CHECK(response.content_json() == nlohmann::json{{"a", 1}});
  CHECK(response.body["choices"][0]["index"] == 0);
}

TEST_CASE("usage is optional; total defaults to the sum", "[model][response]") {
  auto response = parse_chat_response(R"({"choices":[{"message":{"content":"hi"}}]})");
  CHECK_FALSE(response.usage.reported);
  CHECK(response.usage.total_tokens == 0);
  response = parse_chat_response(R"({"choices":[{"message":{"content":"hi"}}],"usage":{"prompt_tokens":3,"completion_tokens":2}})");
  CHECK(response.usage.total_tokens == 5);
}

TEST_CASE("malformed or incomplete responses give errors naming the field", "[model][response]") {
  CHECK_THAT(error_of("{\"choices\": [{\"mess"), Catch::Contains("not valid JSON"));
  CHECK_THAT(error_of("[1,2]"), Catch::Contains("expected a JSON object"));
  CHECK_THAT(error_of("{}"), Catch::Contains("/choices: missing"));
  CHECK_THAT(error_of(R"({"choices":{}})"), Catch::Contains("/choices: found an object, expected an array"));
  CHECK_THAT(error_of(R"({"choices":[]})"), Catch::Contains("/choices: found an empty array"));
  CHECK_THAT(error_of(R"({"choices":[{}]})"), Catch::Contains("/choices/0/message: missing"));
  CHECK_THAT(error_of(R"({"choices":[{"message":{"content":null}}]})"),
             Catch::Contains("/choices/0/message/content: found null, expected a string"));
  CHECK_THAT(error_of(R"({"choices":[{"message":{"content":null,"refusal":"no"}}]})"), Catch::Contains("refused: no"));
  CHECK_THAT(error_of(R"({"choices":[{"message":{"content":"x"}}],"usage":{"prompt_tokens":-1}})"),
             Catch::Contains("/usage/prompt_tokens: found a number -1, expected a non-negative integer"));
  CHECK_THAT(error_of(R"({"choices":[{"message":{"content":"x"}}],"usage":[]})"), Catch::Contains("/usage: found an array"));
  CHECK_THAT(error_of(R"({"error":{"message":"model not loaded"}})"), Catch::Contains("model not loaded"));
}

TEST_CASE("content that is not JSON is reported by content_json", "[model][response]") {
  const auto response = parse_chat_response(R"({"choices":[{"message":{"content":"{\"a\":"},"finish_reason":"length"}]})");
  CHECK_THROWS_WITH(response.content_json(), Catch::Contains("not valid JSON (finish_reason \"length\")"));
}
