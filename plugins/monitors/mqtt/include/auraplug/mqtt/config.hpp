// auraplug/mqtt/config.hpp -- the mqtt monitor's config (docs/configuration.md, "mqtt").
// The host validates it against kConfigSchema before create; parse_config() then fills
// the defaults, resolves password_env, and resolves the tls files against the task folder
// and loads them (mqtt::check_tls). Throws std::runtime_error naming the field.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"
#include "auraplug/mqtt/clock_sync.hpp"
#include "auraplug/mqtt/remote_evidence.hpp"

namespace aura::mqtt_monitor {

inline constexpr const char* kConfigSchema = R"({
  "type": "object",
  "additionalProperties": false,
  "required": ["cell"],
  "properties": {
    "host": {"type": "string", "minLength": 1, "default": "127.0.0.1"},
    "port": {"type": "integer", "minimum": 1, "maximum": 65535, "default": 1883},
    "username": {"type": "string", "default": ""},
    "password": {"type": "string", "default": ""},
    "password_env": {"type": "string", "minLength": 1},
    "client_id": {"type": "string", "default": ""},
    "prefix": {"type": "string", "minLength": 1, "pattern": "^[^#+]+$", "default": "aura"},
    "cell": {"type": "string", "minLength": 1, "pattern": "^[^/#+]+$"},
    "monitors": {"type": "array", "minItems": 1, "items": {"type": "string", "minLength": 1, "pattern": "^[^/#]+$"},
                 "default": ["+"]},
    "qos": {"enum": [0, 1, 2], "default": 1},
    "max_age_s": {"type": "number", "exclusiveMinimum": 0, "default": 2.0},
    "offset_window": {"type": "integer", "minimum": 1, "default": 64},
    "clock_offset_s": {"type": "number"},
    "connect_grace_s": {"type": "number", "minimum": 0, "default": 2.0},
    "status_every_s": {"type": "number", "exclusiveMinimum": 0, "default": 1.0},
    "clock_sync": {"type": "object", "additionalProperties": false,
                   "description": "measure each sender's clock offset by request/response on clock/ping and clock/pong/<monitor>",
                   "properties": {
                     "every_s": {"type": "number", "exclusiveMinimum": 0, "default": 1.0},
                     "window": {"type": "integer", "minimum": 1, "maximum": 1024, "default": 8},
                     "max_delay_s": {"type": "number", "exclusiveMinimum": 0, "default": 0.5}
                   }},
    "tls": {"type": "object", "additionalProperties": false,
            "description": "connect over TLS; files relative to the task folder",
            "properties": {
              "ca_file": {"type": "string", "minLength": 1,
                          "description": "PEM CAs the broker's certificate must chain to; without it, the system's"},
              "cert_file": {"type": "string", "minLength": 1, "description": "PEM client certificate"},
              "key_file": {"type": "string", "minLength": 1, "description": "its unencrypted PEM private key"},
              "insecure": {"type": "boolean", "default": false,
                           "description": "skip the check that the broker's certificate names host"}
            }}
  }
})";

struct Config {
  mqtt::ClientOptions broker;
  std::string prefix = "aura";
  std::string cell;
  std::vector<std::string> monitors{"+"};
  int qos = 1;
  RemoteEvidenceConfig evidence;
  double connect_grace_s = 2.0;
  double status_every_s = 1.0;
  std::optional<ClockSyncConfig> clock_sync;  // absent: offsets from arrival times only

  // <prefix>/<cell>/evidence/<monitor> for each configured monitor ('+' = any).
  std::vector<std::string> topic_filters() const;
  // clock_sync: <prefix>/<cell>/clock/ping (published), <prefix>/<cell>/clock/pong/<monitor> (subscribed).
  std::string ping_topic() const { return prefix + "/" + cell + "/clock/ping"; }
  std::vector<std::string> pong_filters() const;
};

// `task_dir`: where relative tls files are (empty: the working directory).
Config parse_config(const nlohmann::json& config, const std::filesystem::path& task_dir = {});

}  // namespace aura::mqtt_monitor
