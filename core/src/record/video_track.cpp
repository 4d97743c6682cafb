#include "aura/record/video_track.hpp"

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "mkv_writer.hpp"
#include "remux.hpp"

namespace aura::record {

VideoTrack::VideoTrack(VideoTrackOptions options)
    : options_(std::move(options)), writer_(std::make_unique<MkvWriter>()), thread_([this] { run(); }) {}

VideoTrack::~VideoTrack() { close(); }

bool VideoTrack::push(const cv::Mat& image, double t) {
  if (image.empty()) return false;
  std::unique_lock lock(mutex_);
  if (closing_ || aborted_ || error_) {
    ++dropped_;
    return false;
  }
  if (queue_.size() >= options_.queue_frames) {
    if (!options_.block_when_full) {
      ++dropped_;
      return false;
    }
    room_.wait(lock, [this] { return queue_.size() < options_.queue_frames || aborted_ || error_; });
    if (aborted_ || error_) {
      ++dropped_;
      return false;
    }
  }
  lock.unlock();
  Item item{image.clone(), t};  // the copy outside the lock
  lock.lock();
  queue_.push_back(std::move(item));
  ready_.notify_one();
  return true;
}

void VideoTrack::encode(Item& item) {
  try {
    if (!writer_->is_open()) {
      writer_->open(recording_file(), item.image.size(), options_.fps);
      size_ = writer_->size();
    }
    cv::Mat frame = item.image;
    if (frame.size() != size_) cv::resize(item.image, frame, size_);
    if (frame.type() != CV_8UC3) {
      cv::Mat converted;
      if (frame.channels() == 1) cv::cvtColor(frame, converted, cv::COLOR_GRAY2BGR);
      else frame.convertTo(converted, CV_8UC3);
      frame = converted;
    }
    writer_->write(frame);
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e.what();
    ++dropped_;
    room_.notify_all();
    return;
  }
  std::lock_guard lock(mutex_);
  ++written_;
  timestamps_.push_back(item.t);
}

void VideoTrack::run() {
  while (true) {
    Item item;
    {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [this] { return !queue_.empty() || closing_ || aborted_; });
      if (aborted_ || error_) {
        dropped_ += queue_.size();
        queue_.clear();
        room_.notify_all();
        if (closing_ || aborted_) break;
        continue;
      }
      if (queue_.empty()) break;  // closing, drained
      item = std::move(queue_.front());
      queue_.pop_front();
      room_.notify_one();
    }
    encode(item);
  }
  if (!writer_->is_open()) return;
  try {
    writer_->close();
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e.what();
  }
  finalize();
}

std::filesystem::path VideoTrack::recording_file() const {
  std::filesystem::path mkv = options_.file;
  return mkv.replace_extension(".mkv");
}

// The closed Matroska file becomes the MP4; a failed remux keeps the .mkv (nothing lost).
void VideoTrack::finalize() {
  const std::filesystem::path mkv = recording_file();
  if (const auto problem = remux_to_mp4(mkv, options_.file, options_.fps)) {
    std::error_code ec;
    std::filesystem::remove(options_.file, ec);
    std::lock_guard lock(mutex_);
    if (!error_) error_ = "the MP4 could not be written (" + *problem + "); the recording stays in " + mkv.string();
    return;
  }
  std::error_code ec;
  std::filesystem::remove(mkv, ec);
}

std::vector<double> VideoTrack::take_timestamps() {
  std::lock_guard lock(mutex_);
  std::vector<double> out;
  out.swap(timestamps_);
  return out;
}

void VideoTrack::close() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    ready_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

void VideoTrack::abort() {
  {
    std::lock_guard lock(mutex_);
    aborted_ = true;
    ready_.notify_all();
    room_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

std::uint64_t VideoTrack::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

std::uint64_t VideoTrack::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

std::optional<std::string> VideoTrack::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace aura::record
