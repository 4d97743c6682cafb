#include "monitor_scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>
#include <tuple>

#include <boost/asio/post.hpp>
#include <spdlog/spdlog.h>

#include "aura/runtime/emergency_stop.hpp"
#include "aura/runtime/runtime.hpp"

namespace aura::runtime {

namespace {

constexpr const char* kEventSource = "events";
constexpr double kInlineBelowMs = 0.1;  // monitors typically faster than this run inline

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", s);
  return buffer;
}

bool hung(const MonitorRunner& r) { return r.abandoned() && r.in_flight_ns() != 0; }

}  // namespace

// The monitor calls of one cycle on the pool. Shared with the workers, so a call the
// cycle stopped waiting for (abandoned) still has its frames and its flag when it returns.
struct CallGroup {
  explicit CallGroup(const FrameSet& f, std::size_t calls) : frames(f), done(calls, false) {}
  const FrameSet frames;  // a copy: images are shared (cv::Mat), events copied
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<bool> done;
  void finish(std::size_t i) {
    std::lock_guard lock(mutex);
    done[i] = true;
    cv.notify_all();
  }
};

MonitorScheduler::MonitorScheduler(const task::Task& task, const RunOptions& options, plugin::TaskPlugins& plugins,
                                   RuntimeServices& services, world::WorldModel& world, const FrameSource& source,
                                   const RunClock& clock, std::function<void()> on_stop_signal)
    : task_(task),
      options_(options),
      plugins_(plugins),
      services_(services),
      world_(world),
      source_(source),
      clock_(clock),
      on_stop_signal_(std::move(on_stop_signal)) {
  std::vector<std::string> problems;
  for (auto& monitor : plugins.monitors) {
    const plugin::PluginUse* use = nullptr;
    for (const auto& u : task.profile.workflow.monitors)
      if (u.name == monitor->name()) use = &u;
    try {
      MonitorSchedule schedule = resolve_schedule(*use, monitor->capabilities());
      if (options.clock == ClockMode::offline_latency && schedule.slow && !schedule.latency_s) {
        problems.push_back("monitor '" + monitor->name() +
                           "' is slow and declares no latency_s: offline latency mode needs one "
                           "(set it in the plugin's capabilities or use --offline blocking)");
      }
      runners_.push_back(std::make_unique<MonitorRunner>(*monitor, schedule, options.max_consecutive_failures));
    } catch (const std::exception& e) {
      problems.push_back(e.what());
    }
  }
  if (!problems.empty()) {
    std::string message = "monitors cannot be scheduled:";
    for (const auto& p : problems) message += "\n  " + p;
    throw std::runtime_error(message);
  }
  pool_ = std::make_unique<boost::asio::thread_pool>(std::max(1u, options.worker_threads) + runners_.size());
}

bool MonitorScheduler::pace(const FrameSet& frames) const {
  if (source_.info().live) return true;
  if (options_.clock != ClockMode::live) {
    // Offline, optionally paced: media time runs `pace_speed` times faster than the wall
    // clock (the run stays deterministic; nothing is dropped).
    if (options_.pace_speed > 0)
      std::this_thread::sleep_until(clock_.wall_start() + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                                              static_cast<double>(frames.t_ns) / options_.pace_speed)));
    return true;
  }
  const auto due = clock_.wall_start() + std::chrono::nanoseconds(frames.t_ns);
  const auto now = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / source_.info().fps);
  if (now > due + period) return false;  // behind by more than a frame: drop it
  std::this_thread::sleep_until(due);
  return true;
}

void MonitorScheduler::deliver(const nlohmann::json& event) {
  for (auto& runner : runners_) runner->deliver_event(event);
}

void MonitorScheduler::deliver_events(const FrameSet& frames, double t) {
  if (frames.events.empty()) return;
  const std::vector<std::string>& monitor_only = source_.info().monitor_only_events;
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : frames.events) {
    for (auto& runner : runners_) runner->deliver_event(e);
    const auto type = e.find("type");
    if (type != e.end() && type->is_string() &&
        std::find(monitor_only.begin(), monitor_only.end(), type->get_ref<const std::string&>()) != monitor_only.end())
      continue;
    nlohmann::json event = e;
    event.erase("t");
    events.push_back(event);
  }
  if (!events.empty()) services_.submit_from(kEventSource, t, {{"events", events}});
}

// How long the cycle waits for an awaited call of `r` (nullopt: until it returns).
std::optional<double> MonitorScheduler::call_deadline_s(const MonitorRunner& r) const {
  // An isolated call is bounded by its runner's deadline (the runner is killed then): the
  // cycle waits a little longer, so the proxy's fault, not an abandon, ends it.
  if (const auto isolation = r.instance().isolation())
    return isolation->deadline_s + 1.0;
  if (r.schedule().deadline_s) return r.schedule().deadline_s;
  if (task_.profile.workflow.loop.monitor_deadline_s) return task_.profile.workflow.loop.monitor_deadline_s;
  if (options_.clock == ClockMode::live) return 2.0;
  return std::nullopt;
}

// A call may run on the cycle thread only when nothing bounds it: offline, no deadline.
bool MonitorScheduler::may_run_inline(const MonitorRunner& r) const {
  return options_.clock != ClockMode::live && !call_deadline_s(r);
}

void MonitorScheduler::run_monitors(const FrameSet& frames, double t) {
  std::vector<MonitorRunner*> awaited;
  for (auto& runner : runners_) {
    if (!runner->due(frames, t, world_)) continue;
    if (runner->schedule().slow && options_.clock == ClockMode::live) {
      runner->set_busy(true);
      boost::asio::post(*pool_, [r = runner.get(), copy = frames] {
        r->call(copy);
        r->set_busy(false);
      });
      continue;
    }
    awaited.push_back(runner.get());
  }
  if (awaited.empty()) return;
  const bool latency = options_.clock == ClockMode::offline_latency;
  for (auto* r : awaited)
    if (latency && r->schedule().slow) services_.begin_deferral(r->name(), t + *r->schedule().latency_s);
  // Cheap monitors run here; the others fan out to the pool (the order of evidence is
  // fixed by the world model and the evidence log, not by where a call ran).
  std::vector<MonitorRunner*> inline_calls, pooled;
  for (auto* r : awaited)
    (r->typical_ms() < kInlineBelowMs && may_run_inline(*r) ? inline_calls : pooled).push_back(r);
  if (pooled.size() == 1 && inline_calls.empty() && may_run_inline(*pooled.front())) inline_calls.swap(pooled);
  std::shared_ptr<CallGroup> group;
  if (!pooled.empty()) {
    group = std::make_shared<CallGroup>(frames, pooled.size());
    for (std::size_t i = 0; i < pooled.size(); ++i) {
      boost::asio::post(*pool_, [r = pooled[i], group, i] {
        r->call(group->frames);
        group->finish(i);
      });
    }
  }
  for (auto* r : inline_calls) r->call(frames);
  if (group) await_calls(*group, pooled);
  for (auto* r : awaited) {
    if (!(latency && r->schedule().slow)) continue;
    for (auto& d : services_.end_deferral(r->name())) deferred_.push_back(std::move(d));
    r->set_busy_until(t + *r->schedule().latency_s);
  }
}

// Waits for the pooled calls; a call past its deadline (counted from posting) is
// abandoned. A stop signal stops the robot at once; a call still in flight then has
// kStopGraceS to return (a normal call does, and its monitor is stopped cleanly) before it
// is abandoned as hung.
void MonitorScheduler::await_calls(CallGroup& group, const std::vector<MonitorRunner*>& pooled) {
  constexpr double kStopGraceS = 1.0;
  const std::int64_t posted = steady_ns();
  std::int64_t stop_seen = 0;
  std::unique_lock lock(group.mutex);
  while (true) {
    bool waiting = false;
    const std::int64_t now = steady_ns();
    const double elapsed_s = static_cast<double>(now - posted) * 1e-9;
    if (stop_seen == 0 && options_.stop && options_.stop->requested()) {
      stop_seen = now;
      on_stop_signal_();  // the robot first
    }
    const bool grace_over = stop_seen != 0 && static_cast<double>(now - stop_seen) * 1e-9 > kStopGraceS;
    for (std::size_t i = 0; i < pooled.size(); ++i) {
      if (group.done[i] || pooled[i]->abandoned()) continue;
      const auto deadline = call_deadline_s(*pooled[i]);
      if (grace_over) {
        pooled[i]->abandon("on_frame was still running " + seconds_text(kStopGraceS) +
                           " s after a stop signal ended the run");
      } else if (deadline && elapsed_s > *deadline) {
        pooled[i]->abandon("on_frame did not return within its deadline of " + seconds_text(*deadline) +
                           " s (a call that never returns cannot be ended in-process; run the monitor "
                           "with process isolation)");
      } else {
        waiting = true;
      }
    }
    if (!waiting) return;
    group.cv.wait_for(lock, std::chrono::milliseconds(5));
  }
}

void MonitorScheduler::release_deferred(double t) {
  std::stable_sort(deferred_.begin(), deferred_.end(), [](const DeferredEvidence& a, const DeferredEvidence& b) {
    return std::tie(a.release_t, a.record.source, a.record.sequence) <
           std::tie(b.release_t, b.record.source, b.record.sequence);
  });
  auto due_end = std::find_if(deferred_.begin(), deferred_.end(),
                              [t](const DeferredEvidence& d) { return d.release_t > t + 1e-12; });
  for (auto it = deferred_.begin(); it != due_end; ++it) services_.release(std::move(*it));
  deferred_.erase(deferred_.begin(), due_end);
}

std::vector<std::string> MonitorScheduler::check_degraded() {
  std::vector<std::string> stops;
  degradations_seen_.resize(runners_.size(), 0);
  safety_hold_.reset();
  for (std::size_t i = 0; i < runners_.size(); ++i) {
    const auto& runner = runners_[i];
    const auto health = runner->health();
    if (health.degraded && runner->schedule().safety_critical && !safety_hold_)
      safety_hold_ = "safety-critical monitor '" + runner->name() + "' is degraded";
    if (health.degraded && runner->schedule().fatal_when_degraded)
      world_.set_error("monitor '" + runner->name() + "' is degraded: " + health.last_error);
    if (health.degradations > degradations_seen_[i] && runner->schedule().safety_critical)
      stops.push_back("safety-critical monitor '" + runner->name() + "' is degraded: " + health.last_error);
    degradations_seen_[i] = health.degradations;
  }
  return stops;
}

std::string MonitorScheduler::describe_stall() const {
  std::string out;
  const std::int64_t now = steady_ns();
  for (const auto& r : runners_) {
    const std::int64_t since = r->in_flight_ns();
    if (since == 0 || (r->schedule().slow && options_.clock == ClockMode::live)) continue;
    if (!out.empty()) out += "; ";
    out += "monitor '" + r->name() + "' on_frame for " + seconds_text(static_cast<double>(now - since) * 1e-9) + " s";
  }
  return out.empty() ? std::string("the cycle (no monitor call in flight: the engine, an executor or the source)") : out;
}

bool MonitorScheduler::any_hung() const {
  return std::any_of(runners_.begin(), runners_.end(), [](const auto& r) { return hung(*r); });
}

void MonitorScheduler::stop() {
  if (any_hung()) {
    // A call that never returned holds a worker and its instance's lock: neither the pool
    // nor that instance can be joined or stopped. Both are left behind (Runtime's
    // destructor keeps the whole state alive for them).
    spdlog::warn("a monitor call is still in flight; its worker and instance are left running");
  } else {
    pool_->join();  // background monitors finish their current call
  }
  for (auto& monitor : plugins_.monitors) {
    if (std::any_of(runners_.begin(), runners_.end(),
                    [&](const auto& r) { return hung(*r) && r->name() == monitor->name(); }))
      continue;
    try {
      monitor->stop();
    } catch (const std::exception& e) {
      spdlog::warn("stopping monitor '{}': {}", monitor->name(), e.what());
    }
  }
}

std::vector<std::string> MonitorScheduler::hung_monitors() const {
  std::vector<std::string> hung_monitors;
  for (const auto& r : runners_)
    if (hung(*r)) hung_monitors.push_back(r->name());
  return hung_monitors;
}

// Typed text takes the path of speech when a monitor that interprets it is on (capability
// "typed_input", the sound monitor): it maps the text and writes the utterance itself.
// Without one, the text is a raw utterance event.
CommandResult MonitorScheduler::utterance(const Utterance& c, double t) {
  for (auto& runner : runners_) {
    if (!runner->schedule().typed_input || !runner->enabled()) continue;
    runner->deliver_event({{"type", "typed_utterance"}, {"text", c.text}, {"channel", c.source}});
    return {true, "ok", "utterance passed to the monitor '" + runner->name() + "'"};
  }
  const nlohmann::json event = {{"type", "utterance"}, {"text", c.text}, {"channel", c.source}};
  for (auto& runner : runners_) runner->deliver_event(event);
  services_.submit_from(kEventSource, t, {{"events", nlohmann::json::array({event})}});
  return {true, "ok", "utterance queued as a raw event (no monitor takes typed input)"};
}

CommandResult MonitorScheduler::set_enabled(const SetMonitorEnabled& c) {
  for (auto& runner : runners_) {
    if (runner->name() != c.monitor) continue;
    if (!c.enabled && runner->schedule().safety_critical) {
      spdlog::warn("monitor '{}': switching it off refused: it is safety_critical", c.monitor);
      return {false, "safety",
              "monitor '" + c.monitor +
                  "' is safety_critical: it is not switched off during a run (the robot would move without it); "
                  "turn it off in the profile"};
    }
    runner->set_enabled(c.enabled);
    spdlog::info("monitor '{}' {} by the operator", c.monitor, c.enabled ? "enabled" : "disabled");
    return {true, "ok", std::string(c.enabled ? "enabled " : "disabled ") + c.monitor};
  }
  return {false, "unknown_monitor", "no running monitor '" + c.monitor + "'"};
}

}  // namespace aura::runtime
