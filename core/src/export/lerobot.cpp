// aura-eval export lerobot: episodes to a LeRobot v3.0 dataset (aura/export/lerobot.hpp).
#include "aura/export/lerobot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "episode.hpp"
#include "parquet_tool.hpp"
#include "stats.hpp"

namespace aura::exporter {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<std::string> kStateNames{"shoulder_pan", "shoulder_lift", "elbow", "wrist_1",
                                           "wrist_2", "wrist_3", "gripper"};
constexpr const char* kChunkFile = "chunk-000/file-000";

std::string camera_key(const std::string& stream) { return "observation.images." + stream; }

std::string ffmpeg_codec(const std::string& fourcc) {
  static const std::map<std::string, std::string> names{
      {"FMP4", "mpeg4"}, {"mp4v", "mpeg4"}, {"MP4V", "mpeg4"}, {"XVID", "mpeg4"}, {"avc1", "h264"},
      {"h264", "h264"},  {"H264", "h264"},  {"av01", "av1"},   {"hev1", "hevc"},  {"hvc1", "hevc"}};
  const auto it = names.find(fourcc);
  return it != names.end() ? it->second : fourcc;
}

std::string task_text(const fs::path& dir, const std::string& given) {
  if (!given.empty()) return given;
  const fs::path clean = dir.lexically_normal().has_filename() ? dir.lexically_normal() : dir.lexically_normal().parent_path();
  if (clean.parent_path().filename() == "episodes" && !clean.parent_path().parent_path().filename().empty())
    return clean.parent_path().parent_path().filename().string();
  return clean.filename().string();
}

float f32(double v) { return static_cast<float>(v); }

// The per-frame columns of all episodes, in order, and what each frame's stats are computed from.
struct Frames {
  std::vector<float> timestamp;
  std::vector<std::int64_t> frame_index, episode_index, index, task_index, intervention;
  std::vector<std::vector<float>> state, action;
};

void add_episode_frames(const Episode& ep, std::int64_t episode, std::int64_t task, Frames& f) {
  const std::size_t n = ep.state.size();
  for (std::size_t k = 0; k < n; ++k) {
    f.timestamp.push_back(f32(static_cast<double>(k) / ep.fps));
    f.frame_index.push_back(static_cast<std::int64_t>(k));
    f.episode_index.push_back(episode);
    f.index.push_back(static_cast<std::int64_t>(f.index.size()));
    f.task_index.push_back(task);
    f.intervention.push_back(ep.intervention[k]);
    const auto& next = ep.state[k + 1 < n ? k + 1 : k];  // action: the next frame's joints (the last: its own)
    f.state.emplace_back(ep.state[k].begin(), ep.state[k].end());
    f.action.emplace_back(next.begin(), next.end());
  }
}

template <typename T>
std::vector<std::vector<double>> as_rows(const std::vector<T>& column, std::size_t from, std::size_t to) {
  std::vector<std::vector<double>> rows;
  for (std::size_t i = from; i < to; ++i) rows.push_back({static_cast<double>(column[i])});
  return rows;
}

std::vector<std::vector<double>> as_rows(const std::vector<std::vector<float>>& column, std::size_t from, std::size_t to) {
  std::vector<std::vector<double>> rows;
  for (std::size_t i = from; i < to; ++i) rows.emplace_back(column[i].begin(), column[i].end());
  return rows;
}

// stats of every numeric feature over frames [from, to).
json numeric_stats(const Frames& f, std::size_t from, std::size_t to) {
  return {{"timestamp", feature_stats(as_rows(f.timestamp, from, to))},
          {"frame_index", feature_stats(as_rows(f.frame_index, from, to))},
          {"episode_index", feature_stats(as_rows(f.episode_index, from, to))},
          {"index", feature_stats(as_rows(f.index, from, to))},
          {"task_index", feature_stats(as_rows(f.task_index, from, to))},
          {"intervention", feature_stats(as_rows(f.intervention, from, to))},
          {"observation.state", feature_stats(as_rows(f.state, from, to))},
          {"action", feature_stats(as_rows(f.action, from, to))}};
}

// LeRobot's image stats: per channel, shape (3, 1, 1).
json image_stats(const ChannelStats& s) {
  auto cube = [](const std::array<double, 3>& v) { return json::array({{{v[0]}}, {{v[1]}}, {{v[2]}}}); };
  return {{"min", cube(s.min)}, {"max", cube(s.max)}, {"mean", cube(s.mean)}, {"std", cube(s.std)},
          {"count", {static_cast<std::int64_t>(s.count)}}};
}

// Frame-weighted mean of per-episode channel stats; std from the pooled second moments.
ChannelStats pool(const std::vector<ChannelStats>& parts) {
  ChannelStats all;
  all.min.fill(1.0);
  std::array<double, 3> second{};
  for (const auto& p : parts) all.count += p.count;
  for (const auto& p : parts)
    for (std::size_t c = 0; c < 3; ++c) {
      const double w = static_cast<double>(p.count) / static_cast<double>(all.count);
      all.min[c] = std::min(all.min[c], p.min[c]);
      all.max[c] = std::max(all.max[c], p.max[c]);
      all.mean[c] += w * p.mean[c];
      second[c] += w * (p.std[c] * p.std[c] + p.mean[c] * p.mean[c]);
    }
  for (std::size_t c = 0; c < 3; ++c) all.std[c] = std::sqrt(std::max(0.0, second[c] - all.mean[c] * all.mean[c]));
  return all;
}

json scalar_feature(const char* dtype) { return {{"dtype", dtype}, {"shape", {1}}, {"names", nullptr}}; }

json features(const Episode& first) {
  json f = {{"observation.state", {{"dtype", "float32"}, {"shape", {kStateSize}}, {"names", kStateNames}}},
            {"action", {{"dtype", "float32"}, {"shape", {kStateSize}}, {"names", kStateNames}}},
            {"intervention", scalar_feature("int64")},
            {"timestamp", scalar_feature("float32")},
            {"frame_index", scalar_feature("int64")},
            {"episode_index", scalar_feature("int64")},
            {"index", scalar_feature("int64")},
            {"task_index", scalar_feature("int64")}};
  for (const auto& cam : first.cameras)
    f[camera_key(cam.stream)] = {
        {"dtype", "video"},
        {"shape", {cam.height, cam.width, 3}},
        {"names", {"height", "width", "channels"}},
        {"info",
         {{"video.height", cam.height}, {"video.width", cam.width}, {"video.codec", ffmpeg_codec(cam.codec)},
          {"video.fps", first.fps}, {"video.channels", 3}, {"video.is_depth_map", false}, {"has_audio", false}}}};
  return f;
}

json column(const std::string& name, const std::string& type, json values, int size = 0) {
  json c = {{"name", name}, {"type", type}, {"values", std::move(values)}};
  if (size > 0) c["size"] = size;
  return c;
}

void write_json(const fs::path& file, const json& value) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file);
  out << value.dump(4) << "\n";
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
}

void check_out(const fs::path& out) {
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw std::runtime_error(out.string() + ": exists and is not an empty folder (the export writes a new dataset)");
  fs::create_directories(out);
}

}  // namespace

namespace {

std::string chunk_file(std::size_t n) {
  char text[40];
  std::snprintf(text, sizeof text, "chunk-%03zu/file-%03zu", n / 1000, n % 1000);
  return text;
}

// Every episode at one frame rate, with the same cameras, each camera one frame per row.
void check_compatible(const std::vector<Episode>& eps) {
  const Episode& first = eps.front();
  for (const auto& ep : eps) {
    if (ep.fps != first.fps)
      throw std::runtime_error(ep.dir.string() + ": " + std::to_string(ep.fps) + " fps, but " + first.dir.string() +
                               " has " + std::to_string(first.fps) + " (one dataset has one frame rate)");
    if (ep.cameras.size() != first.cameras.size())
      throw std::runtime_error(ep.dir.string() + ": cameras differ from " + first.dir.string() +
                               "'s (every episode needs the same videos, e.g. both or neither with wrist.mp4)");
    for (const auto& cam : ep.cameras)
      if (cam.frames != ep.state.size())
        throw std::runtime_error(cam.file.string() + ": " + std::to_string(cam.frames) + " frames, the workspace video " +
                                 std::to_string(ep.state.size()) + " (LeRobot needs one frame of every camera a row)");
  }
}

json info_json(const std::vector<Episode>& eps, std::size_t frames, std::size_t tasks) {
  return {{"codebase_version", "v3.0"},
          {"robot_type", "ur5"},
          {"fps", eps.front().fps},
          {"features", features(eps.front())},
          {"total_episodes", eps.size()},
          {"total_frames", frames},
          {"total_tasks", tasks},
          {"chunks_size", 1000},
          {"data_files_size_in_mb", 100},
          {"video_files_size_in_mb", 200},
          {"data_path", "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"},
          {"video_path", "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"},
          {"splits", {{"train", "0:" + std::to_string(eps.size())}}}};
}

json data_table(const fs::path& out, const Frames& f) {
  return {{"path", (out / "data" / (std::string(kChunkFile) + ".parquet")).string()},
          {"columns",
           {column("observation.state", "list<float32>", f.state, kStateSize),
            column("action", "list<float32>", f.action, kStateSize), column("intervention", "int64", f.intervention),
            column("timestamp", "float32", f.timestamp), column("frame_index", "int64", f.frame_index),
            column("episode_index", "int64", f.episode_index), column("index", "int64", f.index),
            column("task_index", "int64", f.task_index)}}};
}

// The columns' type in the episodes table, by the stat's JSON shape.
std::string stat_type(const json& value, bool count) {
  std::string type = count ? "int64" : "float64";
  for (const json* v = &value; v->is_array(); v = &v->front()) type = "list<" + type + ">";
  return type;
}

json episodes_table(const fs::path& out, const std::vector<Episode>& eps, const std::vector<std::string>& ep_tasks,
                    const std::vector<json>& ep_stats) {
  std::map<std::string, json> cols;  // name -> values
  std::vector<std::string> order;
  auto put = [&](const std::string& name, json value) {
    if (!cols.count(name)) order.push_back(name);
    cols[name].push_back(std::move(value));
  };
  std::size_t from = 0;
  for (std::size_t e = 0; e < eps.size(); ++e) {
    const std::size_t n = eps[e].state.size();
    put("episode_index", e);
    put("tasks", json::array({ep_tasks[e]}));
    put("length", n);
    put("data/chunk_index", 0);
    put("data/file_index", 0);
    put("dataset_from_index", from);
    put("dataset_to_index", from + n);
    for (const auto& cam : eps[e].cameras) {
      const std::string key = "videos/" + camera_key(cam.stream) + "/";
      put(key + "chunk_index", e / 1000);
      put(key + "file_index", e % 1000);
      put(key + "from_timestamp", 0.0);
      put(key + "to_timestamp", static_cast<double>(n) / eps[e].fps);
    }
    put("meta/episodes/chunk_index", 0);
    put("meta/episodes/file_index", 0);
    for (const auto& [feature, stats] : ep_stats[e].items())
      for (const auto& [stat, value] : stats.items()) put("stats/" + feature + "/" + stat, value);
    from += n;
  }
  json columns = json::array();
  for (const auto& name : order) {
    const bool is_stat = name.rfind("stats/", 0) == 0;
    std::string type = name == "tasks" ? "list<string>" : name.find("timestamp") != std::string::npos ? "float64" : "int64";
    if (is_stat) type = stat_type(cols[name].front(), name.size() > 6 && name.substr(name.size() - 6) == "/count");
    columns.push_back(column(name, type, cols[name]));
  }
  return {{"path", (out / "meta" / "episodes" / (std::string(kChunkFile) + ".parquet")).string()}, {"columns", columns}};
}

// meta/tasks.parquet: task_index with the task text as the (pandas) index, the way LeRobot reads it.
json tasks_table(const fs::path& out, const std::vector<std::string>& tasks) {
  std::vector<std::int64_t> index;
  for (std::size_t i = 0; i < tasks.size(); ++i) index.push_back(static_cast<std::int64_t>(i));
  const json pandas = {{"index_columns", {"task"}}, {"column_indexes", json::array()},
                       {"columns", {{{"name", "task_index"}, {"field_name", "task_index"}, {"pandas_type", "int64"},
                                     {"numpy_type", "int64"}, {"metadata", nullptr}},
                                    {{"name", "task"}, {"field_name", "task"}, {"pandas_type", "unicode"},
                                     {"numpy_type", "object"}, {"metadata", nullptr}}}},
                       {"creator", {{"library", "aura-eval"}, {"version", "1"}}}, {"pandas_version", "2.0.0"}};
  return {{"path", (out / "meta" / "tasks.parquet").string()},
          {"metadata", {{"pandas", pandas.dump()}}},
          {"columns", {column("task_index", "int64", index), column("task", "string", tasks)}}};
}

}  // namespace

LeRobotExportSummary export_lerobot(const LeRobotExportOptions& options) {
  if (options.episodes.empty()) throw std::runtime_error("export lerobot: no episode given");
  check_out(options.out);
  const fs::path writer = options.parquet_writer.empty() ? default_parquet_writer() : options.parquet_writer;
  write_parquet_tables({{"tables", json::array()}}, options.out, writer, options.node);  // node and its packages are there
  std::vector<Episode> eps;
  for (const auto& dir : options.episodes) eps.push_back(read_episode(dir));
  check_compatible(eps);

  std::vector<std::string> tasks, ep_tasks;
  Frames frames;
  std::vector<json> ep_stats;
  std::vector<std::vector<ChannelStats>> camera_parts(eps.front().cameras.size());
  for (std::size_t e = 0; e < eps.size(); ++e) {
    ep_tasks.push_back(task_text(eps[e].dir, options.task));
    auto it = std::find(tasks.begin(), tasks.end(), ep_tasks[e]);
    if (it == tasks.end()) it = tasks.insert(tasks.end(), ep_tasks[e]);
    const std::size_t from = frames.index.size();
    add_episode_frames(eps[e], static_cast<std::int64_t>(e), it - tasks.begin(), frames);
    ep_stats.push_back(numeric_stats(frames, from, frames.index.size()));
    for (std::size_t c = 0; c < eps[e].cameras.size(); ++c) {
      const auto& cam = eps[e].cameras[c];
      ep_stats.back()[camera_key(cam.stream)] = image_stats(cam.stats);
      camera_parts[c].push_back(cam.stats);
      const fs::path video = options.out / "videos" / camera_key(cam.stream) / (chunk_file(e) + ".mp4");
      fs::create_directories(video.parent_path());
      fs::copy_file(cam.file, video);
    }
  }
  json stats = numeric_stats(frames, 0, frames.index.size());
  for (std::size_t c = 0; c < camera_parts.size(); ++c)
    stats[camera_key(eps.front().cameras[c].stream)] = image_stats(pool(camera_parts[c]));

  write_json(options.out / "meta" / "info.json", info_json(eps, frames.index.size(), tasks.size()));
  write_json(options.out / "meta" / "stats.json", stats);
  const json spec = {{"tables", {data_table(options.out, frames), episodes_table(options.out, eps, ep_tasks, ep_stats),
                                 tasks_table(options.out, tasks)}}};
  write_parquet_tables(spec, options.out, writer, options.node);

  LeRobotExportSummary summary;
  summary.episodes = eps.size();
  summary.frames = frames.index.size();
  summary.fps = eps.front().fps;
  for (const auto& cam : eps.front().cameras) summary.cameras.push_back(camera_key(cam.stream));
  return summary;
}

}  // namespace aura::exporter
