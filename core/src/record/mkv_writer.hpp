// mkv_writer.hpp (private to aura_record) -- BGR frames encoded (MPEG-4 part 2, libavcodec)
// into a Matroska file that survives a killed process (libavformat).
//
// Unlike an MP4, a Matroska file needs no index written at its end. The muxer closes a
// cluster every second of video and the file is flushed after every packet, so a process
// killed mid-recording leaves a file FFmpeg decodes up to about the last second. Frame k has
// the time k / fps. Every `fps` frames is a key frame, so decoding a cut file loses at most
// the frames after the last whole packet.
// open() takes the first frame's size (rounded down to even: the encoder's 4:2:0 needs it).
// THREAD: one owner (the video track's thread).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace aura::record {

class MkvWriter {
 public:
  MkvWriter();
  ~MkvWriter();  // close()
  MkvWriter(const MkvWriter&) = delete;
  MkvWriter& operator=(const MkvWriter&) = delete;

  // Throws std::runtime_error naming the file and FFmpeg's reason.
  void open(const std::filesystem::path& file, cv::Size size, double fps);
  bool is_open() const;
  cv::Size size() const;
  // A BGR8 frame of size(); throws std::runtime_error when FFmpeg refuses it.
  void write(const cv::Mat& bgr);
  // Flushes the encoder and writes the file's end; safe when not open.
  void close();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace aura::record
