#include "aura/runtime/emergency_stop.hpp"

#include <chrono>
#include <exception>

#include <spdlog/spdlog.h>

#include "aura/plugin/instance.hpp"

namespace aura::runtime {
namespace {

// How long a stop waits for an isolated executor that is inside another call before it
// kills the executor's process (the arm stops with it): far above a status poll (tens of
// µs), below a human's reaction time.
constexpr std::chrono::milliseconds kIsolatedStopGrace{250};

}  // namespace

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void EmergencyStop::arm(plugin::SkillExecutorInstance* executor, std::uint64_t run, std::string skill) {
  std::lock_guard lock(mutex_);
  executor_ = executor;
  run_ = run;
  skill_ = std::move(skill);
}

void EmergencyStop::disarm() {
  std::lock_guard lock(mutex_);
  executor_ = nullptr;
  run_ = 0;
  skill_.clear();
}

StopSent EmergencyStop::trigger(std::string origin, std::string reason) {
  std::lock_guard lock(mutex_);
  StopSent sent{std::move(origin), std::move(reason), skill_, run_, 0, {}};
  if (executor_) {
    try {
      executor_->interrupt_if_busy(kIsolatedStopGrace, sent.origin + ": " + sent.reason);
      executor_->cancel(run_);
    } catch (const std::exception& e) {
      sent.error = e.what();
    }
    executor_ = nullptr;  // one cancel per run; the cycle records the end
  }
  sent.sent_ns = steady_ns();
  if (!sent.error.empty()) spdlog::error("stop ({}): cancelling '{}' failed: {}", sent.origin, sent.skill, sent.error);
  else if (!sent.skill.empty()) spdlog::warn("stop ({}): '{}' cancelled: {}", sent.origin, sent.skill, sent.reason);
  sent_.push_back(sent);
  return sent;
}

std::vector<StopSent> EmergencyStop::take_sent() {
  std::lock_guard lock(mutex_);
  std::vector<StopSent> out;
  out.swap(sent_);
  return out;
}

}  // namespace aura::runtime
