#include "auraplug/perception/overlay.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace aura::perception {
namespace {

const std::array<cv::Scalar, 6> kRegionColours = {cv::Scalar(230, 120, 40), cv::Scalar(60, 190, 60),
                                                   cv::Scalar(200, 60, 200), cv::Scalar(40, 200, 230),
                                                   cv::Scalar(160, 160, 40), cv::Scalar(90, 90, 220)};

void put_label(cv::Mat& image, const std::string& text, cv::Point at, const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
  cv::rectangle(image, {at.x, at.y - size.height - 2}, {at.x + size.width + 2, at.y + baseline}, cv::Scalar(0, 0, 0),
                cv::FILLED);
  cv::putText(image, text, {at.x + 1, at.y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat render_overlay(const cv::Mat& bgr, const SceneState& state) {
  cv::Mat out = bgr.clone();
  std::size_t index = 0;
  for (const auto& [id, region] : state.regions) {
    const cv::Scalar colour = kRegionColours[index++ % kRegionColours.size()];
    if (!region.initialized) continue;
    const cv::Rect box = region.mask.box & cv::Rect(0, 0, out.cols, out.rows);
    if (box.area() <= 0) continue;
    cv::Mat roi = out(box);
    cv::Mat tint(roi.size(), roi.type(), region.mask_held ? colour * 0.5 : colour);
    cv::Mat blended;
    cv::addWeighted(roi, 0.55, tint, 0.45, 0.0, blended);
    blended.copyTo(roi, region.mask.bits(box - region.mask.box.tl()));
    cv::polylines(out, region.contours, true, colour, 2);
    put_label(out, id + (region.visible ? "" : " (not seen)"), cv::Point(region.centroid), colour);
  }
  for (const auto& [id, object] : state.objects) {
    if (!object.ever_seen) continue;
    const cv::Scalar colour = object.visible ? cv::Scalar(40, 40, 230) : cv::Scalar(150, 150, 150);
    std::vector<std::vector<cv::Point>> outline;
    cv::findContours(object.mask.bits.clone(), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, object.mask.box.tl());
    cv::polylines(out, outline, true, colour, 1);
    cv::rectangle(out, object.mask.box, colour, 2);
    char rho[32];
    std::snprintf(rho, sizeof rho, " rho=%.2f", object.overlap);
    put_label(out, id + " -> " + object.location + " [" + to_string(object.rule) + rho + "]",
              {object.mask.box.x, std::max(12, object.mask.box.y - 4)}, cv::Scalar(255, 255, 255));
  }
  return out;
}

OverlayWriter::OverlayWriter(OverlaySettings settings) : settings_(std::move(settings)) {
  std::error_code ec;
  std::filesystem::create_directories(settings_.dir, ec);
  if (ec) throw std::runtime_error("overlay dir \"" + settings_.dir + "\": " + ec.message());
}

std::optional<std::string> OverlayWriter::maybe_write(const cv::Mat& bgr, const SceneState& state) {
  const bool due = frames_++ % static_cast<std::uint64_t>(settings_.every_n_frames) == 0;
  if (!due) return std::nullopt;
  char name[64];
  std::snprintf(name, sizeof name, "perception_%08llu.png", static_cast<unsigned long long>(state.sequence));
  const std::string path = (std::filesystem::path(settings_.dir) / name).string();
  if (!cv::imwrite(path, render_overlay(bgr, state))) throw std::runtime_error("cannot write overlay " + path);
  return path;
}

}  // namespace aura::perception
