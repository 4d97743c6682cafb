// aura/runtime/run_clock.hpp -- the host clock plugins see through host->now_ns.
//
// Live runs use the steady clock, counted from the start of the run. Offline runs use the
// media time of the frame being processed, which only the cycle advances, so everything
// a plugin stamps is a function of the recording, not of how fast this machine is.
// THREAD: now_ns() from any thread; set_media_ns() from the cycle thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace aura::runtime {

class RunClock {
 public:
  explicit RunClock(bool live) : live_(live), start_(std::chrono::steady_clock::now()) {}

  bool live() const { return live_; }

  std::int64_t now_ns() const {
    if (!live_) return media_ns_.load(std::memory_order_acquire);
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now() - start_).count();
  }
  double now_s() const { return static_cast<double>(now_ns()) * 1e-9; }

  // Offline: the media time of the current frame. Live: ignored.
  void set_media_ns(std::int64_t t_ns) { media_ns_.store(t_ns, std::memory_order_release); }

  // Wall time since the run started, whatever the mode (for pacing and progress).
  std::chrono::steady_clock::duration wall_elapsed() const {
    return std::chrono::steady_clock::now() - start_;
  }
  std::chrono::steady_clock::time_point wall_start() const { return start_; }

 private:
  bool live_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::int64_t> media_ns_{0};
};

}  // namespace aura::runtime
