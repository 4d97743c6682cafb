// auraplug/pose/pose_input.hpp -- where a pose monitor's messages come from: its config's
// "source" ("events": source events of type "event_type"; "http": a pose service), and
// "http" ({"url", "timeout_s", "jpeg_quality"}: auraplug/pose/http_pose_client.hpp).
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "auraplug/pose/http_pose_client.hpp"

namespace aura::pose {

struct PoseInput {
  std::string source = "events";  // "events" | "http"
  std::string event_type;
  HttpSettings http;
};

// The JSON Schema properties of those keys, to open a monitor's kConfigSchema "properties"
// (a string literal, so a schema can be one constant: "{... \"properties\": {"
// AURAPLUG_POSE_INPUT_PROPERTIES ", \"more\": ...}}").
#define AURAPLUG_POSE_INPUT_PROPERTIES \
  R"("source": {"enum": ["events", "http"]}, "event_type": {"type": "string", "minLength": 1}, "http": {"type": "object", "additionalProperties": false, "required": ["url"], "properties": {"url": {"type": "string", "pattern": "^https?://"}, "timeout_s": {"type": "number", "exclusiveMinimum": 0}, "jpeg_quality": {"type": "integer", "minimum": 1, "maximum": 100}}})"

// Those keys of `config` over `defaults`. Throws std::invalid_argument ("<who>: config
// /http/url: ...") when the source is "http" and no URL is given.
PoseInput parse_pose_input(const nlohmann::json& config, PoseInput defaults, std::string_view who);

}  // namespace aura::pose
