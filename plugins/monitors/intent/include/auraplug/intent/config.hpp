// auraplug/intent/config.hpp -- the intent monitor's config (kConfigSchema; the host validates
// it before create, absent fields take the defaults below) and the run facts it depends on.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::intent {

enum class PreviousState { none, self, ground_truth };

struct IntentConfig {
  std::string endpoint;                 // "" = the host's default endpoint
  std::optional<double> every_s;        // cadence (capabilities); neither set = every 2 s
  std::optional<int> every_n_frames;
  // World field that, when present, must be truthy for a call: an activity signal. The
  // runtime calls through a gate whose field does not exist, so this default only acts
  // once some monitor publishes extensions.activity.active.
  std::string gate = "extensions.activity.active";
  std::optional<double> latency_s;      // for --offline latency
  int window = 4;                       // K: the last K frames the monitor received
  std::string anchor_image;             // "" = none; relative to the task folder
  PreviousState previous_state = PreviousState::self;
  std::string annotations = "source";   // for ground_truth: "source" or a file
  bool include_perception = false;      // object locations from the world in the prompt
  std::string prompt;                   // "" = <task>/prompts/intent.md, else the built-in one
  int image_max_side = 640;
  int image_jpeg_quality = 85;
  std::optional<int> max_tokens;
  std::string log = "intent.jsonl";     // under the run's output dir; "" = none
};

IntentConfig parse_config(const nlohmann::json& config);
const char* to_string(PreviousState mode);

inline constexpr const char* kConfigSchema = R"schema({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "endpoint": {"type": "string", "minLength": 1},
    "every_s": {"type": "number", "exclusiveMinimum": 0},
    "every_n_frames": {"type": "integer", "minimum": 1},
    "gate": {"type": "string", "minLength": 1},
    "latency_s": {"type": "number", "minimum": 0},
    "window": {"type": "integer", "minimum": 1, "maximum": 32},
    "anchor_image": {"type": "string", "minLength": 1},
    "previous_state": {"enum": ["none", "self", "ground_truth"]},
    "annotations": {"type": "string", "minLength": 1},
    "include_perception": {"type": "boolean"},
    "prompt": {"type": "string", "minLength": 1},
    "image_max_side": {"type": "integer", "minimum": 16, "maximum": 16384},
    "image_jpeg_quality": {"type": "integer", "minimum": 1, "maximum": 100},
    "max_tokens": {"type": "integer", "minimum": 1},
    "log": {"type": "string"}
  }
})schema";

}  // namespace aura::intent
