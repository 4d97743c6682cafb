#include "aura/model/endpoint_config.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "aura/json/pointer.hpp"

namespace aura::model {

namespace {

bool is_env_name(const std::string& name) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool letter = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!letter && !(digit && i > 0)) return false;
  }
  return true;
}

// Collects diagnostics for one endpoint object.
class FieldReader {
 public:
  FieldReader(const nlohmann::json& object, const std::string& file, const std::string& pointer,
              std::vector<Diagnostic>& out)
      : object_(object), file_(file), pointer_(pointer), out_(out) {}

  void error(const std::string& key, const std::string& message) {
    out_.push_back(Diagnostic{file_, key.empty() ? pointer_ : json::child_pointer(pointer_, key),
                              0, 0, message});
  }

  const nlohmann::json* find(const std::string& key) {
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  void string(const std::string& key, std::string& target, bool required,
              const std::function<std::string(const std::string&)>& check = {}) {
    const nlohmann::json* value = find(key);
    if (!value) {
      if (required) error("", "missing required field \"" + key + "\" (a string)");
      return;
    }
    if (!value->is_string()) {
      error(key, "found " + describe_json(*value) + ", expected a string");
      return;
    }
    const std::string text = value->get<std::string>();
    if (check) {
      const std::string problem = check(text);
      if (!problem.empty()) {
        error(key, "found " + describe_json(*value) + ", expected " + problem);
        return;
      }
    }
    target = text;
  }

  void number(const std::string& key, double& target, double minimum, double maximum,
              bool exclusive_minimum) {
    const nlohmann::json* value = find(key);
    if (!value) return;
    const std::string range = std::string(exclusive_minimum ? "> " : ">= ") + format(minimum) +
                              " and <= " + format(maximum);
    if (!value->is_number()) {
      error(key, "found " + describe_json(*value) + ", expected a number " + range);
      return;
    }
    const double number = value->get<double>();
    if (!std::isfinite(number) || (exclusive_minimum ? number <= minimum : number < minimum) ||
        number > maximum) {
      error(key, "found " + describe_json(*value) + ", expected a number " + range);
      return;
    }
    target = number;
  }

  void integer(const std::string& key, long long& target, long long minimum, long long maximum) {
    const nlohmann::json* value = find(key);
    if (!value) return;
    const std::string range = ">= " + std::to_string(minimum) + " and <= " + std::to_string(maximum);
    bool ok = false;
    long long number = 0;
    if (value->is_number_integer()) {
      if (value->is_number_unsigned()) {
        const auto u = value->get<std::uint64_t>();
        ok = u <= static_cast<std::uint64_t>(std::numeric_limits<long long>::max());
        number = static_cast<long long>(u);
      } else {
        ok = true;
        number = value->get<long long>();
      }
    }
    if (!ok || number < minimum || number > maximum) {
      error(key, "found " + describe_json(*value) + ", expected an integer " + range);
      return;
    }
    target = number;
  }

 private:
  static std::string format(double value) { return nlohmann::json(value).dump(); }

  const nlohmann::json& object_;
  const std::string& file_;
  const std::string& pointer_;
  std::vector<Diagnostic>& out_;
};

const std::vector<std::string>& known_fields() {
  static const std::vector<std::string> fields = {
      "base_url",          "model",         "api_key_env",    "timeout_s",
      "connect_timeout_s", "max_retries",   "temperature",    "max_tokens",
      "backoff_initial_s", "backoff_max_s", "backoff_jitter", "jitter_seed",
      "image_max_side",    "image_jpeg_quality", "proxy",     "ca_file",
      "unreachable_cooldown_s"};
  return fields;
}

void parse_into(const nlohmann::json& value, const std::string& file, const std::string& pointer,
                EndpointConfig& config, std::vector<Diagnostic>& diagnostics) {
  if (!value.is_object()) {
    diagnostics.push_back(Diagnostic{file, pointer, 0, 0,
                                     "found " + describe_json(value) + ", expected an endpoint object "
                                     "{\"base_url\": ..., \"model\": ...}"});
    return;
  }
  FieldReader reader(value, file, pointer, diagnostics);
  for (const auto& [key, field] : value.items()) {
    (void)field;
    if (key.rfind("x-", 0) == 0) continue;
    bool known = false;
    for (const auto& name : known_fields()) known = known || name == key;
    if (!known) {
      std::string list;
      for (const auto& name : known_fields()) list += (list.empty() ? "" : ", ") + name;
      reader.error(key, "unknown field \"" + key + "\", expected one of " + list +
                            " (or an \"x-\" prefixed extension)");
    }
  }
  // Trailing slashes are dropped before the check, so what is stored is what was checked.
  reader.string("base_url", config.base_url, true, [](std::string text) -> std::string {
    while (!text.empty() && text.back() == '/') text.pop_back();
    const bool http = text.rfind("http://", 0) == 0 && text.size() > 7;
    const bool https = text.rfind("https://", 0) == 0 && text.size() > 8;
    if (!http && !https) return "an http:// or https:// URL such as \"http://127.0.0.1:8080/v1\"";
    for (char c : text) {
      if (static_cast<unsigned char>(c) <= 0x20 || c == 0x7f) return "a URL without spaces or control characters";
    }
    if (text.find('?') != std::string::npos || text.find('#') != std::string::npos)
      return "a base URL without query or fragment (\"/chat/completions\" is appended to it)";
    return "";
  });
  while (!config.base_url.empty() && config.base_url.back() == '/') config.base_url.pop_back();
  reader.string("model", config.model, true, [](const std::string& text) -> std::string {
    return text.empty() ? "a non-empty model name" : "";
  });
  // The value is never quoted back: a user who pasted the key itself here must not find
  // it in a log.
  if (const nlohmann::json* env = reader.find("api_key_env")) {
    if (env->is_string() && is_env_name(env->get<std::string>())) {
      config.api_key_env = env->get<std::string>();
    } else {
      reader.error("api_key_env", std::string("found ") + (env->is_string() ? "a string that is not" : "a value that is not") +
                                      " a variable name, expected the NAME of an environment variable "
                                      "([A-Za-z_][A-Za-z0-9_]*) that holds the key, not the key itself");
    }
  }
  reader.number("timeout_s", config.timeout_s, 0.0, 86400.0, true);
  reader.number("connect_timeout_s", config.connect_timeout_s, 0.0, 3600.0, true);
  long long integer = config.max_retries;
  reader.integer("max_retries", integer, 0, 20);
  config.max_retries = static_cast<int>(integer);
  reader.number("temperature", config.temperature, 0.0, 2.0, false);
  if (reader.find("max_tokens")) {
    integer = 0;
    const std::size_t before = diagnostics.size();
    reader.integer("max_tokens", integer, 1, 10'000'000);
    if (diagnostics.size() == before) config.max_tokens = static_cast<int>(integer);
  }
  reader.number("backoff_initial_s", config.backoff_initial_s, 0.0, 3600.0, false);
  reader.number("backoff_max_s", config.backoff_max_s, 0.0, 3600.0, false);
  reader.number("backoff_jitter", config.backoff_jitter, 0.0, 1.0, false);
  reader.number("unreachable_cooldown_s", config.unreachable_cooldown_s, 0.0, 86400.0, false);
  integer = static_cast<long long>(config.jitter_seed);
  reader.integer("jitter_seed", integer, 0, std::numeric_limits<long long>::max());
  config.jitter_seed = static_cast<std::uint64_t>(integer);
  integer = config.image_max_side;
  reader.integer("image_max_side", integer, 16, 16384);
  config.image_max_side = static_cast<int>(integer);
  integer = config.image_jpeg_quality;
  reader.integer("image_jpeg_quality", integer, 1, 100);
  config.image_jpeg_quality = static_cast<int>(integer);
  if (const nlohmann::json* proxy = reader.find("proxy")) {
    if (proxy->is_string()) config.proxy = proxy->get<std::string>();
    else reader.error("proxy", "found " + describe_json(*proxy) + ", expected a proxy URL string (\"\" = no proxy)");
  }
  reader.string("ca_file", config.ca_file, false);
  if (config.backoff_max_s < config.backoff_initial_s && reader.find("backoff_max_s")) {
    reader.error("backoff_max_s", "found " + describe_json(*reader.find("backoff_max_s")) +
                                      ", expected a value >= backoff_initial_s (" +
                                      nlohmann::json(config.backoff_initial_s).dump() + ")");
  }
}

}  // namespace

EndpointConfig parse_endpoint_config(const nlohmann::json& value, const std::string& name,
                                     const std::string& file, const std::string& pointer) {
  EndpointConfig config;
  config.name = name;
  std::vector<Diagnostic> diagnostics;
  parse_into(value, file, pointer, config, diagnostics);
  if (!diagnostics.empty()) throw DiagnosticError(std::move(diagnostics));
  return config;
}

std::map<std::string, EndpointConfig> parse_model_endpoints(const nlohmann::json& value,
                                                            const std::string& file,
                                                            const std::string& pointer) {
  std::vector<Diagnostic> diagnostics;
  std::map<std::string, EndpointConfig> endpoints;
  if (!value.is_object()) {
    diagnostics.push_back(Diagnostic{file, pointer, 0, 0,
                                     "found " + describe_json(value) +
                                         ", expected an object of named endpoints {\"default\": {...}}"});
    throw DiagnosticError(std::move(diagnostics));
  }
  for (const auto& [name, entry] : value.items()) {
    if (name.empty()) {
      diagnostics.push_back(Diagnostic{file, pointer + "/", 0, 0, "found an empty endpoint name, expected a name"});
      continue;
    }
    EndpointConfig config;
    config.name = name;
    parse_into(entry, file, json::child_pointer(pointer, name), config, diagnostics);
    endpoints.emplace(name, std::move(config));
  }
  if (!diagnostics.empty()) throw DiagnosticError(std::move(diagnostics));
  return endpoints;
}

nlohmann::json to_json(const EndpointConfig& config) {
  nlohmann::json out = {{"base_url", config.base_url},
                        {"model", config.model},
                        {"timeout_s", config.timeout_s},
                        {"connect_timeout_s", config.connect_timeout_s},
                        {"max_retries", config.max_retries},
                        {"temperature", config.temperature},
                        {"backoff_initial_s", config.backoff_initial_s},
                        {"backoff_max_s", config.backoff_max_s},
                        {"backoff_jitter", config.backoff_jitter},
                        {"jitter_seed", config.jitter_seed},
                        {"image_max_side", config.image_max_side},
                        {"image_jpeg_quality", config.image_jpeg_quality},
                        {"unreachable_cooldown_s", config.unreachable_cooldown_s}};
  if (!config.api_key_env.empty()) out["api_key_env"] = config.api_key_env;
  if (config.max_tokens) out["max_tokens"] = *config.max_tokens;
  if (config.proxy) out["proxy"] = *config.proxy;
  if (!config.ca_file.empty()) out["ca_file"] = config.ca_file;
  return out;
}

}  // namespace aura::model
