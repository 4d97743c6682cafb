// Reads one episode folder for the LeRobot export (episode.hpp).
#include "episode.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include <hdf5.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

namespace aura::exporter {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error(file.string() + ": " + what);
}

std::string fourcc_text(double value) {
  const auto code = static_cast<unsigned>(value);
  std::string text;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xFF);
    if (c > ' ' && c < 127) text += c;
  }
  return text.empty() ? "unknown" : text;
}

// Decodes every frame: count, size, per-channel min/max/mean/std of pixel values in [0, 1].
CameraVideo read_video(const fs::path& file, const std::string& stream) {
  cv::VideoCapture capture(file.string(), cv::CAP_FFMPEG);
  if (!capture.isOpened()) fail(file, "cannot open the video (OpenCV's FFmpeg reader)");
  CameraVideo video;
  video.stream = stream;
  video.file = file;
  video.fps = capture.get(cv::CAP_PROP_FPS);
  video.codec = fourcc_text(capture.get(cv::CAP_PROP_FOURCC));
  std::array<double, 3> sum{}, sum_sq{};
  video.stats.min.fill(1.0);
  double pixels = 0.0;
  cv::Mat frame;
  while (capture.read(frame)) {
    if (frame.empty()) break;
    if (frame.type() != CV_8UC3) fail(file, "frame " + std::to_string(video.frames) + " is not 8-bit BGR");
    if (video.frames == 0) {
      video.width = frame.cols;
      video.height = frame.rows;
    }
    std::vector<cv::Mat> bgr;
    cv::split(frame, bgr);
    for (int c = 0; c < 3; ++c) {
      const cv::Mat& plane = bgr[static_cast<std::size_t>(2 - c)];  // RGB order
      double lo = 0, hi = 0;
      cv::minMaxLoc(plane, &lo, &hi);
      const auto i = static_cast<std::size_t>(c);
      video.stats.min[i] = std::min(video.stats.min[i], lo / 255.0);
      video.stats.max[i] = std::max(video.stats.max[i], hi / 255.0);
      sum[i] += cv::sum(plane)[0] / 255.0;
      sum_sq[i] += plane.dot(plane) / (255.0 * 255.0);
    }
    pixels += static_cast<double>(frame.total());
    ++video.frames;
  }
  if (video.frames == 0) fail(file, "no frame could be decoded");
  for (std::size_t i = 0; i < 3; ++i) {
    video.stats.mean[i] = sum[i] / pixels;
    video.stats.std[i] = std::sqrt(std::max(0.0, sum_sq[i] / pixels - video.stats.mean[i] * video.stats.mean[i]));
  }
  video.stats.count = video.frames;
  return video;
}

json read_json_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& error) {
    fail(file, std::string("not valid JSON: ") + error.what());
  }
}

struct Samples {
  std::vector<double> t;
  std::vector<StateRow> state;
};

// joints.jsonl (the twin's shipped episodes): {"t", "q": [6], "gripper"} a line.
Samples read_joints_jsonl(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot open");
  Samples s;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string at = "line " + std::to_string(number) + ": ";
    json row;
    try {
      row = json::parse(line);
    } catch (const json::exception& error) {
      fail(file, at + "not valid JSON: " + error.what());
    }
    if (!row.is_object() || !row.contains("t") || !row["t"].is_number()) fail(file, at + "expected a number \"t\"");
    if (!row.contains("q") || !row["q"].is_array() || row["q"].size() != 6)
      fail(file, at + "expected \"q\": an array of 6 joint positions");
    StateRow state{};
    for (std::size_t j = 0; j < 6; ++j) {
      if (!row["q"][j].is_number()) fail(file, at + "q[" + std::to_string(j) + "] is not a number");
      state[j] = row["q"][j].get<double>();
    }
    const auto gripper = row.find("gripper");
    if (gripper != row.end() && !gripper->is_number()) fail(file, at + "\"gripper\" is not a number");
    state[6] = gripper != row.end() ? gripper->get<double>() : 0.0;
    s.t.push_back(row["t"].get<double>());
    s.state.push_back(state);
  }
  return s;
}

// One dataset of doubles, shape (N) or (N, columns), read whole.
std::vector<double> read_h5_doubles(long long h5file, const fs::path& file, const std::string& name,
                                    std::size_t columns) {
  if (H5Lexists(h5file, name.c_str(), H5P_DEFAULT) <= 0) fail(file, "no dataset " + name);
  const hid_t dataset = H5Dopen2(h5file, name.c_str(), H5P_DEFAULT);
  if (dataset < 0) fail(file, "cannot open dataset " + name);
  const hid_t space = H5Dget_space(dataset);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  H5Sclose(space);
  const std::size_t width = rank == 2 ? static_cast<std::size_t>(dims[1]) : 1;
  if (rank < 1 || rank > 2 || width != columns) {
    H5Dclose(dataset);
    fail(file, name + ": expected shape (N" + (columns > 1 ? ", " + std::to_string(columns) : std::string()) + ")");
  }
  std::vector<double> values(static_cast<std::size_t>(dims[0]) * width);
  const herr_t status = values.empty() ? 0 : H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(dataset);
  if (status < 0) fail(file, "cannot read dataset " + name);
  return values;
}

// signals.h5 (a recording): /robot/t, /robot/joint_positions (N, 6), /robot/gripper, and the
// workspace frames' times /video/workspace/t.
Samples read_signals(const fs::path& file, std::vector<double>& frame_time) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported here, not printed by the library
  const hid_t h5 = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (h5 < 0) fail(file, "cannot open as HDF5");
  Samples s;
  try {
    s.t = read_h5_doubles(h5, file, "/robot/t", 1);
    const auto q = read_h5_doubles(h5, file, "/robot/joint_positions", 6);
    const auto gripper = read_h5_doubles(h5, file, "/robot/gripper", 1);
    if (q.size() != 6 * s.t.size() || gripper.size() != s.t.size())
      fail(file, "/robot/t, /robot/joint_positions and /robot/gripper have different lengths");
    for (std::size_t i = 0; i < s.t.size(); ++i) {
      StateRow row{};
      std::copy_n(q.begin() + static_cast<std::ptrdiff_t>(6 * i), 6, row.begin());
      row[6] = gripper[i];
      s.state.push_back(row);
    }
    if (H5Lexists(h5, "/video", H5P_DEFAULT) > 0 && H5Lexists(h5, "/video/workspace", H5P_DEFAULT) > 0)
      frame_time = read_h5_doubles(h5, file, "/video/workspace/t", 1);
  } catch (...) {
    H5Fclose(h5);
    throw;
  }
  H5Fclose(h5);
  return s;
}

fs::path required(const fs::path& dir, const std::string& name, const std::string& why) {
  const fs::path file = dir / name;
  if (!fs::is_regular_file(file)) fail(dir, "missing " + name + " (" + why + ")");
  return file;
}

std::vector<long long> label_interventions(const fs::path& file, const std::vector<double>& frame_time) {
  const json annotations = read_json_file(file);
  std::vector<long long> label(frame_time.size(), 0);
  if (!annotations.is_object() || !annotations.contains("interventions") || !annotations["interventions"].is_array())
    fail(file, "expected an object with an \"interventions\" array");
  std::size_t index = 0;
  for (const auto& item : annotations["interventions"]) {
    const std::string at = "interventions[" + std::to_string(index++) + "]: ";
    if (!item.is_object() || !item.contains("start") || !item["start"].is_number() || !item.contains("end") ||
        !item["end"].is_number())
      fail(file, at + "expected numbers \"start\" and \"end\" (s)");
    const double start = item["start"].get<double>(), end = item["end"].get<double>();
    for (std::size_t k = 0; k < frame_time.size(); ++k)
      if (frame_time[k] >= start && frame_time[k] < end) label[k] = 1;
  }
  return label;
}

}  // namespace

Episode read_episode(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir, "not an episode folder");
  Episode ep;
  ep.dir = dir;
  const fs::path annotations = required(dir, "annotations.json", "the episode's labeled interventions");
  if (!fs::is_regular_file(dir / "workspace.mp4") && fs::is_regular_file(dir / "workspace.mkv"))
    fail(dir, "has workspace.mkv but no workspace.mp4: a recording killed before its end (docs/recording.md); LeRobot's "
              "videos are MP4, so rewrite it first: ffmpeg -i workspace.mkv -c copy workspace.mp4");
  const fs::path workspace = required(dir, "workspace.mp4", "the workspace video");
  const bool has_signals = fs::is_regular_file(dir / "signals.h5");
  if (!has_signals && !fs::is_regular_file(dir / "joints.jsonl"))
    fail(dir, "missing signals.h5 or joints.jsonl (the robot's joint positions)");

  ep.cameras.push_back(read_video(workspace, "workspace"));
  if (fs::is_regular_file(dir / "wrist.mp4")) ep.cameras.push_back(read_video(dir / "wrist.mp4", "wrist"));
  const double fps = ep.cameras.front().fps;
  if (!std::isfinite(fps) || fps <= 0.0 || std::abs(fps - std::round(fps)) > 1e-3)
    fail(workspace, "frame rate " + std::to_string(fps) + " is not a whole number of frames per second (LeRobot's fps is an integer)");
  ep.fps = static_cast<int>(std::lround(fps));
  const std::size_t frames = ep.cameras.front().frames;

  const Samples samples = has_signals ? read_signals(dir / "signals.h5", ep.frame_time) : read_joints_jsonl(dir / "joints.jsonl");
  const fs::path robot_file = dir / (has_signals ? "signals.h5" : "joints.jsonl");
  if (samples.t.empty()) fail(robot_file, "no robot samples");
  if (!std::is_sorted(samples.t.begin(), samples.t.end())) fail(robot_file, "the sample times are not in order");
  if (ep.frame_time.size() != frames) {  // no per-frame times (or they disagree with the video): frame k at k/fps
    if (!ep.frame_time.empty())
      spdlog::warn("{}: /video/workspace/t has {} times, workspace.mp4 {} frames; the robot is sampled at frame k / fps",
                   (dir / "signals.h5").string(), ep.frame_time.size(), frames);
    ep.frame_time.resize(frames);
    for (std::size_t k = 0; k < frames; ++k) ep.frame_time[k] = static_cast<double>(k) / ep.fps;
  }
  for (const double t : ep.frame_time) {  // the latest sample at or before the frame (the first before any)
    const auto after = std::upper_bound(samples.t.begin(), samples.t.end(), t);
    const auto i = after == samples.t.begin() ? 0 : static_cast<std::size_t>(after - samples.t.begin() - 1);
    ep.state.push_back(samples.state[i]);
  }
  ep.intervention = label_interventions(annotations, ep.frame_time);
  return ep;
}

}  // namespace aura::exporter
