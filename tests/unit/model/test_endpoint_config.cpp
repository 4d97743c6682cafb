#include <catch2/catch.hpp>

#include "aura/model/endpoint_config.hpp"

using aura::DiagnosticError;
using aura::model::parse_endpoint_config;
using aura::model::parse_model_endpoints;
using nlohmann::json;

namespace {
std::vector<aura::Diagnostic> diagnostics_of(const json& value) {
  try {
    parse_endpoint_config(value, "default", "task_profile.json", "/model_endpoints/default");
  } catch (const DiagnosticError& error) {
    return error.diagnostics();
  }
  FAIL("expected a DiagnosticError");
  return {};
}
}  // namespace

TEST_CASE("an endpoint needs only base_url and model; the rest has documented defaults", "[model][config]") {
  const auto config = parse_endpoint_config(json{{"base_url", "http://127.0.0.1:8080/v1/"}, {"model", "qwen"}},
                                            "default", "p.json", "/model_endpoints/default");
  CHECK(config.base_url == "http://127.0.0.1:8080/v1");  // trailing slash removed
  CHECK(config.model == "qwen");
  CHECK(config.api_key_env.empty());
  CHECK(config.timeout_s == 30.0);
  CHECK(config.connect_timeout_s == 10.0);
  CHECK(config.max_retries == 3);
  CHECK(config.temperature == 0.0);
  CHECK_FALSE(config.max_tokens.has_value());
  CHECK(config.image_max_side == 1024);
  CHECK(config.image_jpeg_quality == 85);
  CHECK_FALSE(config.proxy.has_value());
}

TEST_CASE("every endpoint field is read", "[model][config]") {
  const json value = {{"base_url", "https://api.example.com/v1"}, {"model", "m"}, {"api_key_env", "AURA_API_KEY"},
                      {"timeout_s", 12.5}, {"connect_timeout_s", 3}, {"max_retries", 5}, {"temperature", 0.7},
                      {"max_tokens", 512}, {"backoff_initial_s", 0.25}, {"backoff_max_s", 4}, {"backoff_jitter", 0.5},
                      {"jitter_seed", 42}, {"image_max_side", 640}, {"image_jpeg_quality", 70},
                      {"proxy", "http://proxy.local:3128"}, {"ca_file", "/etc/ssl/my.pem"}, {"x-note", "ignored"}};
  const auto config = parse_endpoint_config(value, "cloud", "p.json", "/model_endpoints/cloud");
  CHECK(config.name == "cloud");
  CHECK(config.api_key_env == "AURA_API_KEY");
  CHECK(config.timeout_s == 12.5);
  CHECK(config.connect_timeout_s == 3.0);
  CHECK(config.max_retries == 5);
  CHECK(config.temperature == 0.7);
  CHECK(config.max_tokens == 512);
  CHECK(config.backoff_initial_s == 0.25);
  CHECK(config.backoff_max_s == 4.0);
  CHECK(config.backoff_jitter == 0.5);
  CHECK(config.jitter_seed == 42u);
  CHECK(config.image_max_side == 640);
  CHECK(config.image_jpeg_quality == 70);
  CHECK(config.proxy == "http://proxy.local:3128");
  CHECK(config.ca_file == "/etc/ssl/my.pem");
  // to_json gives back what parses to the same config.
  const auto again = parse_endpoint_config(aura::model::to_json(config), "cloud", "p.json", "/x");
  CHECK(aura::model::to_json(again) == aura::model::to_json(config));
}

TEST_CASE("every bad endpoint field is reported at once with file, pointer and expectation", "[model][config]") {
  const auto diagnostics = diagnostics_of(json{{"base_url", "ftp://host"}, {"timeout_s", -1}, {"max_retries", 2.5},
                                               {"temperature", "hot"}, {"image_jpeg_quality", 101}, {"colour", "red"}});
  REQUIRE(diagnostics.size() == 7);
  std::vector<std::string> texts;
  for (const auto& d : diagnostics) {
    CHECK(d.file == "task_profile.json");
    texts.push_back(d.to_string());
  }
  const auto has = [&](const std::string& needle) {
    for (const auto& text : texts)
      if (text.find(needle) != std::string::npos) return true;
    return false;
  };
  CHECK(has("/model_endpoints/default/colour: unknown field \"colour\""));
  CHECK(has("/model_endpoints/default/base_url: found string \"ftp://host\", expected an http:// or https:// URL"));
  CHECK(has("/model_endpoints/default: missing required field \"model\""));
  CHECK(has("/model_endpoints/default/timeout_s: found number -1, expected a number > 0"));
  CHECK(has("/model_endpoints/default/max_retries: found number 2.5, expected an integer >= 0 and <= 20"));
  CHECK(has("/model_endpoints/default/temperature: found string \"hot\", expected a number >= 0"));
  CHECK(has("/model_endpoints/default/image_jpeg_quality: found number 101, expected an integer >= 1 and <= 100"));
}

TEST_CASE("an api_key_env holding a key instead of a name is refused without echoing it", "[model][config]") {
  const std::string secret = "sk-live-0123456789abcdef";
  const auto diagnostics = diagnostics_of(json{{"base_url", "http://h/v1"}, {"model", "m"}, {"api_key_env", secret}});
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].pointer == "/model_endpoints/default/api_key_env");
  CHECK(diagnostics[0].message.find("NAME of an environment variable") != std::string::npos);
  CHECK(diagnostics[0].to_string().find(secret) == std::string::npos);
}

TEST_CASE("model_endpoints is an object of named endpoints", "[model][config]") {
  const json value = {{"default", {{"base_url", "http://127.0.0.1:8080/v1"}, {"model", "a"}}},
                      {"cloud/eu", {{"base_url", "https://x/v1"}}}};
  try {
    parse_model_endpoints(value, "p.json", "/model_endpoints");
    FAIL("expected a DiagnosticError");
  } catch (const DiagnosticError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].pointer == "/model_endpoints/cloud~1eu");  // JSON pointer escaping
  }
  const auto endpoints = parse_model_endpoints(json{{"default", value["default"]}}, "p.json", "/model_endpoints");
  REQUIRE(endpoints.size() == 1);
  CHECK(endpoints.at("default").name == "default");
  CHECK_THROWS_AS(parse_model_endpoints(json::array(), "p.json", "/model_endpoints"), DiagnosticError);
  CHECK_THROWS_AS(parse_endpoint_config(json("http://x"), "d", "p.json", "/model_endpoints/d"), DiagnosticError);
}

TEST_CASE("base_url is checked after trailing slashes are dropped", "[model][config]") {
  CHECK_THROWS_AS(parse_endpoint_config(json{{"base_url", "http:///"}, {"model", "m"}}, "d", "p.json", "/e"), DiagnosticError);
  CHECK_THROWS_AS(parse_endpoint_config(json{{"base_url", "http://h/v1?x=1"}, {"model", "m"}}, "d", "p.json", "/e"), DiagnosticError);
  CHECK(parse_endpoint_config(json{{"base_url", "http://h:1/v1//"}, {"model", "m"}}, "d", "p.json", "/e").base_url == "http://h:1/v1");
}
