// Synthetic workspace frames drawn with OpenCV for the perception tests and benchmark:
// a dark floor, flat-coloured tables, bottles as small upright rectangles and an optional
// skin-coloured "arm" rectangle drawn last, over everything.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace aura::perception::test {

inline const cv::Scalar kFloor(50, 50, 50);           // grey: saturation 0
inline const cv::Scalar kTable(40, 90, 140);          // brown: H ~15, S ~182, V 140
inline const cv::Scalar kBottle(60, 180, 60);         // green: H 60
inline const cv::Scalar kCup(200, 80, 40);            // blue: H ~111
inline const cv::Scalar kArm(150, 175, 225);          // skin: H ~11, S ~85, V 225
inline const cv::Size kBottleSize(24, 50);

inline const cv::Rect kLeftTable(40, 200, 220, 240);   // x 40..259
inline const cv::Rect kRightTable(380, 200, 220, 240); // x 380..599

struct Scene {
  std::vector<cv::Rect> tables = {kLeftTable, kRightTable};
  std::vector<cv::Point> bottles;  // centres
  std::vector<cv::Point> cups;     // centres
  std::optional<cv::Rect> arm;
};

inline Scene make_scene(std::vector<cv::Point> bottles, std::vector<cv::Point> cups = {},
                        std::optional<cv::Rect> arm = std::nullopt,
                        std::vector<cv::Rect> tables = {kLeftTable, kRightTable}) {
  Scene scene;
  scene.tables = std::move(tables);
  scene.bottles = std::move(bottles);
  scene.cups = std::move(cups);
  scene.arm = arm;
  return scene;
}

inline cv::Rect bottle_box(cv::Point centre) {
  return {centre.x - kBottleSize.width / 2, centre.y - kBottleSize.height / 2, kBottleSize.width, kBottleSize.height};
}

inline cv::Mat draw(const Scene& scene, cv::Size size = {640, 480}) {
  cv::Mat image(size, CV_8UC3, kFloor);
  for (const auto& t : scene.tables) cv::rectangle(image, t, kTable, cv::FILLED);
  for (const auto& b : scene.bottles) cv::rectangle(image, bottle_box(b), kBottle, cv::FILLED);
  for (const auto& c : scene.cups) cv::circle(image, c, 14, kCup, cv::FILLED);
  if (scene.arm) cv::rectangle(image, *scene.arm, kArm, cv::FILLED);
  return image;
}

// Colour labels matching the palette above (OpenCV HSV units).
inline nlohmann::json color_settings() {
  return nlohmann::json::parse(R"({
    "labels": {
      "table":  {"ranges": [{"lo": [5, 140, 80], "hi": [25, 255, 180]}], "min_area_px": 2000},
      "bottle": {"ranges": [{"lo": [50, 120, 100], "hi": [70, 255, 255]}], "min_area_px": 150},
      "cup":    {"ranges": [{"lo": [100, 120, 100], "hi": [125, 255, 255]}], "min_area_px": 150}
    },
    "morph_kernel_px": 5
  })");
}

// A complete colour-backend configuration for two tables and two identical bottles.
inline nlohmann::json two_table_config() {
  nlohmann::json c = {
      {"backend", "color"},
      {"color", color_settings()},
      {"regions", {{"table", {"storage_area", "workplace"}}}},
      {"storage_region", "storage_area"},
      {"objects", {{"bottle", {"resin_bottle", "hardener_bottle"}}, {"cup", {"mixing_cup"}}}},
      {"min_overlap", 0.6},
      {"proximity_max_px", 40}};
  return c;
}

inline nlohmann::json hand_layup_scene() {
  return nlohmann::json::parse(R"({
    "regions": [{"id": "storage_area", "kind": "table"}, {"id": "workplace", "kind": "table"}],
    "objects": [{"id": "resin_bottle", "class": "bottle", "location": "storage_area"},
                {"id": "hardener_bottle", "class": "bottle", "location": "storage_area"},
                {"id": "mixing_cup", "class": "cup", "location": "workplace"}],
    "agents": [{"id": "human", "kind": "human"}, {"id": "robot", "kind": "robot", "status": "idle"}],
    "relations": []
  })");
}

}  // namespace aura::perception::test
