// aura/record/video_track.hpp -- one camera stream written to video on its own thread.
//
// push() hands a frame (copied: the source may reuse its buffer) and its media time to a
// bounded queue; the track's thread encodes it (MPEG-4 part 2, libavcodec, the rate given)
// into `file` with the extension .mkv: Matroska, flushed every packet with a cluster a
// second, so a killed process leaves a file FFmpeg reads up to about its last second. It is
// opened on the first frame with that frame's size (rounded down to even; later frames of
// another size are scaled to it). When the queue is full, push() either waits for room
// (block_when_full: offline runs, where every frame must land) or drops the frame and counts
// it (live runs: the cycle never waits for the encoder). take_timestamps() returns the media
// times of the frames encoded since the last call, frame k of the file being the k-th time.
// close() drains the queue, closes the .mkv and rewrites it as `file` (MP4, no re-encoding,
// frame k at k / fps: remux.hpp), removing the .mkv; when that fails the .mkv stays and
// error() says so. A writer that cannot open sets error() and drops everything after; so
// does abort(), which the recorder calls when it stops recording (what was written is still
// finalized).
// THREAD: push(), take_timestamps(), close(), abort() from any thread.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <memory>

#include <opencv2/core.hpp>

namespace aura::record {

class MkvWriter;

struct VideoTrackOptions {
  std::filesystem::path file;
  double fps = 10.0;
  std::size_t queue_frames = 32;
  bool block_when_full = false;
};

class VideoTrack {
 public:
  explicit VideoTrack(VideoTrackOptions options);
  ~VideoTrack();  // close()
  VideoTrack(const VideoTrack&) = delete;
  VideoTrack& operator=(const VideoTrack&) = delete;

  // False when the frame was dropped (queue full without blocking, or the track failed).
  bool push(const cv::Mat& image, double t);
  std::vector<double> take_timestamps();
  void close();
  void abort();

  std::uint64_t written() const;
  std::uint64_t dropped() const;
  std::optional<std::string> error() const;
  const std::filesystem::path& file() const { return options_.file; }

 private:
  struct Item {
    cv::Mat image;
    double t = 0.0;
  };
  void run();
  void encode(Item& item);
  std::filesystem::path recording_file() const;  // `file` with the extension .mkv
  void finalize();

  VideoTrackOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<Item> queue_;
  std::vector<double> timestamps_;
  std::uint64_t written_ = 0, dropped_ = 0;
  std::optional<std::string> error_;
  bool closing_ = false, aborted_ = false;
  std::unique_ptr<MkvWriter> writer_;  // the thread's
  cv::Size size_;
  std::thread thread_;  // last: starts once the rest is built
};

}  // namespace aura::record
