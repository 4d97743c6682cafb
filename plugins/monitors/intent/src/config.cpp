#include "auraplug/intent/config.hpp"

namespace aura::intent {

IntentConfig parse_config(const nlohmann::json& c) {
  IntentConfig out;
  if (!c.is_object()) return out;
  out.endpoint = c.value("endpoint", out.endpoint);
  if (c.contains("every_s")) out.every_s = c["every_s"].get<double>();
  if (c.contains("every_n_frames")) out.every_n_frames = c["every_n_frames"].get<int>();
  out.gate = c.value("gate", out.gate);
  if (c.contains("latency_s")) out.latency_s = c["latency_s"].get<double>();
  out.window = c.value("window", out.window);
  out.anchor_image = c.value("anchor_image", out.anchor_image);
  const std::string mode = c.value("previous_state", std::string("self"));
  out.previous_state = mode == "none" ? PreviousState::none
                       : mode == "ground_truth" ? PreviousState::ground_truth
                                                : PreviousState::self;
  out.annotations = c.value("annotations", out.annotations);
  out.include_perception = c.value("include_perception", out.include_perception);
  out.prompt = c.value("prompt", out.prompt);
  out.image_max_side = c.value("image_max_side", out.image_max_side);
  out.image_jpeg_quality = c.value("image_jpeg_quality", out.image_jpeg_quality);
  if (c.contains("max_tokens")) out.max_tokens = c["max_tokens"].get<int>();
  out.log = c.value("log", out.log);
  return out;
}

const char* to_string(PreviousState mode) {
  switch (mode) {
    case PreviousState::none: return "none";
    case PreviousState::self: return "self";
    case PreviousState::ground_truth: return "ground_truth";
  }
  return "?";
}

}  // namespace aura::intent
