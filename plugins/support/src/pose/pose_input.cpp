#include "auraplug/pose/pose_input.hpp"

#include <stdexcept>
#include <utility>

namespace aura::pose {

PoseInput parse_pose_input(const nlohmann::json& config, PoseInput defaults, std::string_view who) {
  PoseInput in = std::move(defaults);
  in.source = config.value("source", in.source);
  in.event_type = config.value("event_type", in.event_type);
  if (config.contains("http")) {
    const auto& h = config["http"];
    in.http.url = h.value("url", std::string());
    in.http.timeout_s = h.value("timeout_s", in.http.timeout_s);
    in.http.jpeg_quality = h.value("jpeg_quality", in.http.jpeg_quality);
  }
  if (in.source == "http" && in.http.url.empty())
    throw std::invalid_argument(std::string(who) +
                                ": config /http/url: found nothing, expected the pose service URL (source is \"http\")");
  return in;
}

}  // namespace aura::pose
