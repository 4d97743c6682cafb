// Internal to aura_export: one episode folder read into per-frame rows.
//
// read_episode() decodes every video (frame count, size, per-channel pixel statistics),
// samples the robot at each workspace frame's time (the latest sample at or before it),
// and labels each frame inside an annotated intervention. Throws std::runtime_error naming
// the episode and the file on a missing or unreadable file.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace aura::exporter {

inline constexpr std::size_t kStateSize = 7;  // six joints (rad) and the gripper (0 open .. 1 closed)
using StateRow = std::array<double, kStateSize>;

struct ChannelStats {  // over every pixel of every frame, RGB order, values in [0, 1]
  std::array<double, 3> min{}, max{}, mean{}, std{};
  std::size_t count = 0;  // frames
};

struct CameraVideo {
  std::string stream;  // "workspace", "wrist"
  std::filesystem::path file;
  int width = 0, height = 0;
  double fps = 0.0;
  std::string codec;  // the FourCC OpenCV reports, e.g. "mp4v"
  std::size_t frames = 0;
  ChannelStats stats;
};

struct Episode {
  std::filesystem::path dir;
  int fps = 0;
  std::vector<double> frame_time;  // s, when frame k was taken (signals.h5 /video/workspace/t, else k/fps)
  std::vector<StateRow> state;     // per frame
  std::vector<long long> intervention;  // per frame: 1 inside an annotated intervention, else 0
  std::vector<CameraVideo> cameras;     // workspace first
};

Episode read_episode(const std::filesystem::path& dir);

}  // namespace aura::exporter
