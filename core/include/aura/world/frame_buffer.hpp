// aura/world/frame_buffer.hpp -- the rolling buffer of recent frames (per-cycle sensing).
//
// Keeps the last `capacity` frames, oldest first. A Frame holds its metadata and a shared,
// type-erased payload (the runtime stores its decoded image there, e.g. a
// std::shared_ptr<const cv::Mat> converted to std::shared_ptr<const void>); the world model
// never looks inside it. Snapshots list the metadata only. Writer thread only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace aura::world {

struct Frame {
  std::uint64_t index = 0;  // frame number in its source
  double t = 0.0;           // seconds (media or clock time)
  int width = 0;
  int height = 0;
  std::string source;  // the frame source's name ("camera", "episode:hand_layup_01")
  std::shared_ptr<const void> payload;
};

class FrameBuffer {
 public:
  explicit FrameBuffer(std::size_t capacity) : slots_(capacity) {
    if (capacity == 0) throw std::invalid_argument("frame buffer: capacity must be at least 1");
  }

  void push(Frame frame) {
    slots_[(start_ + size_) % slots_.size()] = std::move(frame);
    if (size_ < slots_.size()) ++size_;
    else start_ = (start_ + 1) % slots_.size();
    ++pushed_;
  }

  std::size_t capacity() const { return slots_.size(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::uint64_t pushed() const { return pushed_; }  // frames ever pushed
  // 0 is the oldest kept frame, size()-1 the newest.
  const Frame& operator[](std::size_t i) const { return slots_[(start_ + i) % slots_.size()]; }
  const Frame* latest() const { return size_ ? &(*this)[size_ - 1] : nullptr; }

 private:
  std::vector<Frame> slots_;
  std::size_t start_ = 0;
  std::size_t size_ = 0;
  std::uint64_t pushed_ = 0;
};

}  // namespace aura::world
