// aura/runtime/stop_request.hpp -- a request from outside a run to end it.
//
// The host owns one (aura-host: set by SIGINT/SIGTERM, see aura/host/signals.hpp) and
// passes it in RunOptions::stop; the runtime only reads it, every cycle, in the watchdog
// and while it waits for monitor calls, and stops the robot once when it is set. request()
// is async-signal-safe (lock-free atomics only), so a signal handler may call it.
#pragma once

#include <atomic>

namespace aura::runtime {

class StopRequest {
 public:
  // signal: the signal that asks for the stop, 0 for a request from code (a test, a shutdown).
  void request(int signal = 0) noexcept {
    signal_.store(signal, std::memory_order_relaxed);
    requested_.store(true, std::memory_order_release);
  }
  bool requested() const noexcept { return requested_.load(std::memory_order_acquire); }
  int signal() const noexcept { return signal_.load(std::memory_order_relaxed); }

 private:
  static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
                "a signal handler may only touch lock-free atomics");
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
};

}  // namespace aura::runtime
