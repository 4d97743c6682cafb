#include "aura/record/video_track.hpp"

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

namespace aura::record {

VideoTrack::VideoTrack(VideoTrackOptions options) : options_(std::move(options)), thread_([this] { run(); }) {}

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
  if (!writer_.isOpened()) {
    size_ = item.image.size();
    writer_.open(options_.file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options_.fps,
                 size_, true);
    if (!writer_.isOpened()) {
      std::lock_guard lock(mutex_);
      error_ = options_.file.string() + ": FFmpeg cannot write an mp4v video here";
      ++dropped_;
      room_.notify_all();
      return;
    }
  }
  cv::Mat frame = item.image;
  if (frame.size() != size_) cv::resize(item.image, frame, size_);
  if (frame.type() != CV_8UC3) {
    cv::Mat converted;
    if (frame.channels() == 1) cv::cvtColor(frame, converted, cv::COLOR_GRAY2BGR);
    else frame.convertTo(converted, CV_8UC3);
    frame = converted;
  }
  writer_.write(frame);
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
  if (writer_.isOpened()) writer_.release();  // writes the MP4's index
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
