// The perception monitor plugin: the aura_perception_core library behind the C ABI.
#include <memory>
#include <optional>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "aura/perception/config.hpp"
#include "aura/perception/config_schema.hpp"
#include "aura/perception/evidence.hpp"
#include "aura/perception/overlay.hpp"
#include "aura/perception/segmenter.hpp"
#include "aura/perception/tracker.hpp"

namespace aura::perception {
namespace {

std::string diagnostics_text(const DiagnosticError& e) {
  std::string text;
  for (const auto& d : e.diagnostics()) text += (text.empty() ? "" : "\n") + d.to_string();
  return text;
}

PerceptionConfig load_config(std::string_view text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("perception config is not JSON: ") + e.what());
  }
  try {
    return parse_config(j, "perception config");
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, diagnostics_text(e));
  }
}

// A BGR8 view of the frame (no copy for BGR8), or a converted copy.
cv::Mat bgr_of(const sdk::Frame& f) {
  auto* data = const_cast<std::uint8_t*>(f.data);
  const int w = static_cast<int>(f.width), h = static_cast<int>(f.height);
  cv::Mat out;
  switch (f.pixel_format) {
    case AURA_PIXEL_BGR8: return cv::Mat(h, w, CV_8UC3, data, f.stride);
    case AURA_PIXEL_RGB8: cv::cvtColor(cv::Mat(h, w, CV_8UC3, data, f.stride), out, cv::COLOR_RGB2BGR); return out;
    case AURA_PIXEL_BGRA8: cv::cvtColor(cv::Mat(h, w, CV_8UC4, data, f.stride), out, cv::COLOR_BGRA2BGR); return out;
    case AURA_PIXEL_GRAY8: cv::cvtColor(cv::Mat(h, w, CV_8UC1, data, f.stride), out, cv::COLOR_GRAY2BGR); return out;
    default:
      throw sdk::Error(AURA_INVALID_ARGUMENT, "perception: unsupported pixel format " + std::to_string(f.pixel_format));
  }
}

}  // namespace

class PerceptionMonitor final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "perception";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Segments regions and objects (colour, ArUco or an HTTP segmentation service) and assigns objects to regions";
  static constexpr const char* kConfigSchema = aura::perception::kConfigSchema;

  PerceptionMonitor(sdk::Host host, std::string_view config_json)
      : Monitor(host), config_(load_config(config_json)), tracker_(config_), evidence_(config_.full_refresh_frames) {
    const nlohmann::json task = nlohmann::json::parse(host.read_task());
    const auto problems = check_against_scene(config_, task.value("scene", nlohmann::json::object()), "perception config");
    if (!problems.empty()) throw sdk::Error(AURA_INVALID_ARGUMENT, diagnostics_text(DiagnosticError(problems)));
    segmenter_ = make_segmenter(config_);
    if (config_.overlay) overlay_.emplace(*config_.overlay);
  }

  void on_frame(const sdk::Frame& frame) override {
    const cv::Mat bgr = bgr_of(frame);
    std::vector<Detection> detections;
    try {
      detections = segmenter_->segment(bgr);
    } catch (const SegmentationError& e) {
      if (failures_++ == 0) host().warn(std::string("perception: frame skipped: ") + e.what());
      return;
    }
    if (failures_ > 0) {
      host().info("perception: segmentation recovered after " + std::to_string(failures_) + " failed frame(s)");
      failures_ = 0;
    }
    const SceneState& state = tracker_.update(detections, frame.timestamp_ns, frame.sequence);
    std::string overlay_path;
    if (overlay_) overlay_path = overlay_->maybe_write(bgr, state).value_or("");
    if (auto patch = evidence_.build(state, overlay_path))
      sdk::check(host().emit_evidence(patch->dump()), "perception: emit_evidence");
  }

  std::string capabilities() const override {
    nlohmann::json caps = {{"slow", config_.schedule.slow.value_or(config_.backend == Backend::http)}};
    if (config_.schedule.every_s) caps["every_s"] = *config_.schedule.every_s;
    else caps["every_n_frames"] = config_.schedule.every_n_frames.value_or(1);
    return caps.dump();
  }

 private:
  PerceptionConfig config_;
  SceneTracker tracker_;
  EvidenceBuilder evidence_;
  std::unique_ptr<Segmenter> segmenter_;
  std::optional<OverlayWriter> overlay_;
  std::uint64_t failures_ = 0;
};

}  // namespace aura::perception

AURA_PLUGIN(aura::perception::PerceptionMonitor)
