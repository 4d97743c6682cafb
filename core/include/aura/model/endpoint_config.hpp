// aura/model/endpoint_config.hpp -- one model endpoint as declared in the task profile.
//
//   "model_endpoints": {
//     "default": {"base_url": "http://127.0.0.1:8080/v1", "model": "qwen2.5-vl-7b",
//                 "api_key_env": "AURA_API_KEY", "timeout_s": 30, "max_retries": 3,
//                 "temperature": 0.0}}
//
// Only base_url and model are required; every other field has the default below. Unknown
// fields are errors unless prefixed "x-". The key itself is never part of the config: the
// config names an environment variable, read at call time. docs/models.md lists the fields.
// Parsing collects every problem and throws one aura::DiagnosticError (file + JSON pointer
// + "found X, expected Y").
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::model {

struct EndpointConfig {
  std::string name = "default";  // the key under model_endpoints
  std::string base_url;          // "http(s)://host:port/v1"; requests go to base_url + "/chat/completions"
  std::string model;             // sent as "model"
  std::string api_key_env;       // name of the environment variable holding the key; "" = no key
  double timeout_s = 30.0;       // whole transfer, per attempt
  double connect_timeout_s = 10.0;
  int max_retries = 3;           // extra attempts after the first on 429, 5xx and transport errors
  double temperature = 0.0;      // used when the request does not set one
  std::optional<int> max_tokens; // used when the request does not set one
  double backoff_initial_s = 0.5;  // delay before the first retry; doubles per retry
  double backoff_max_s = 30.0;     // cap of a delay, also of an honoured Retry-After
  double backoff_jitter = 0.2;     // fraction in [0, 1]: a delay is scaled by a factor in [1 - j, 1]
  std::uint64_t jitter_seed = 0;   // seed of the deterministic jitter sequence
  int image_max_side = 1024;     // images are downscaled so that max(width, height) <= this
  int image_jpeg_quality = 85;   // 1..100
  // Absent: libcurl's default (the http_proxy / https_proxy / no_proxy environment
  // variables). A string: that proxy URL. "": no proxy, even if the environment sets one.
  std::optional<std::string> proxy;
  std::string ca_file;           // PEM bundle for TLS verification; "" = the system store
  // After a call ends in a transport error or timeout (all retries spent), calls to this
  // endpoint fail at once (ErrorKind::unreachable) for this long; 0 = always try.
  double unreachable_cooldown_s = 30.0;
};

// Parses one endpoint object. `file` and `pointer` locate it for diagnostics
// (e.g. "tasks/x/task_profile.json", "/model_endpoints/default").
EndpointConfig parse_endpoint_config(const nlohmann::json& value, const std::string& name,
                                     const std::string& file, const std::string& pointer);

// Parses the whole "model_endpoints" object (name -> endpoint); `pointer` is where it is
// in the file ("/model_endpoints").
std::map<std::string, EndpointConfig> parse_model_endpoints(const nlohmann::json& value,
                                                            const std::string& file,
                                                            const std::string& pointer);

// The config as JSON (what parse_endpoint_config accepts; optional fields only when set).
nlohmann::json to_json(const EndpointConfig& config);

}  // namespace aura::model
