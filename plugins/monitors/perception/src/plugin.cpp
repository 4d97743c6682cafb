// The perception monitor plugin: the aura_perception_core library behind the C ABI.
#include <memory>
#include <optional>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "auraplug/perception/config.hpp"
#include "auraplug/perception/config_schema.hpp"
#include "auraplug/perception/evidence.hpp"
#include "auraplug/perception/overlay.hpp"
#include "auraplug/perception/segmenter.hpp"
#include "auraplug/perception/tracker.hpp"
#include "auraplug/support/frame.hpp"
#include "auraplug/support/json.hpp"

namespace aura::perception {
namespace {

PerceptionConfig load_config(std::string_view text) {
  const nlohmann::json config = support::parse_or_throw(text, "perception", "config");
  try {
    return parse_config(config, "perception config");
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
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
    const nlohmann::json task = support::parse_object_or_throw(host.read_task(), kName, "read_task's answer");
    const auto problems = check_against_scene(config_, task.value("scene", nlohmann::json::object()), "perception config");
    if (!problems.empty()) throw sdk::Error(AURA_INVALID_ARGUMENT, DiagnosticError(problems).what());
    segmenter_ = make_segmenter(config_);
    if (config_.overlay) overlay_.emplace(*config_.overlay);
  }

  void on_frame(const sdk::Frame& frame) override {
    const cv::Mat bgr = support::bgr_of(frame, kName);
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
    const auto patch = evidence_.build(state, overlay_path);
    if (patch && host().emit_evidence(patch->dump()) != AURA_OK) host().warn("perception: the host refused the evidence");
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
