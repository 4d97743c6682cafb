// aura/runtime/monitor_runner.hpp -- hosting one monitor instance in the cycle.
//
// A runner decides whether its monitor is due on a tick (rate: every N frames or every T
// seconds; gate: a world field that must be truthy; the streams it wants), hands it the
// frame, and keeps its health: calls, drops, failures in a row (degraded after N), deadline
// misses (stale), and call latencies for the summary's percentiles.
//
// Fast monitors are called on a pool worker and awaited within the cycle. Slow monitors:
//  - live: run in the background on the newest frame; a frame that arrives while the
//    monitor is busy is dropped (latest frame wins); the cycle never waits;
//  - offline blocking: awaited like fast monitors;
//  - offline latency: awaited, but their evidence is held until t + latency_s and the
//    monitor counts as busy until then (so it skips the frames a live run would skip).
// An awaited call that outlives its deadline is abandoned (abandon()): the monitor is
// degraded and the cycle goes on without it. The call itself cannot be ended in-process;
// it keeps its worker until it returns (process isolation is the remedy for a plugin that
// never does). Events for a monitor whose call is in flight are queued and handed over
// before its next call, so delivering one never blocks the cycle on the plugin's lock.
// THREAD: due()/deliver_event()/abandon() on the cycle thread; call() on a worker;
// in_flight_ns()/health()/status_json() from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/plugin/instance.hpp"
#include "aura/task/workflow_config.hpp"
#include "aura/source/frame_source.hpp"
#include "aura/world/world_model.hpp"

namespace aura::runtime {

struct MonitorSchedule {
  int every_n_frames = 1;
  std::optional<double> every_s;
  std::optional<std::string> gate;       // world field (or extensions.a.b) that must be truthy
  bool slow = false;
  std::optional<double> latency_s;       // offline latency mode
  std::optional<double> deadline_s;      // a call longer than this is stale
  std::vector<std::string> streams{"workspace"};
  bool typed_input = false;              // interprets typed text (capability "typed_input")
  // Capability "recovers": a monitor degraded by failures in a row (e.g. its broker went
  // away) stays due, and its first successful call clears the degradation.
  bool recovers = false;
  bool fatal_when_degraded = false;
  bool safety_critical = false;          // the robot is stopped when it degrades
  int priority = 0;
};

// The plugin's declared capabilities overridden by the profile's use entry. Throws
// std::runtime_error naming the instance for a malformed capabilities object.
MonitorSchedule resolve_schedule(const task::PluginUse& use,
                                 const std::optional<nlohmann::json>& capabilities);

struct MonitorHealth {
  std::uint64_t calls = 0;
  std::uint64_t skipped_rate = 0;   // not due by its rate
  std::uint64_t skipped_gate = 0;   // gate closed
  std::uint64_t dropped_busy = 0;   // due but still busy with an earlier frame
  std::uint64_t failures = 0;
  std::uint64_t stale = 0;          // calls past their deadline
  int consecutive_failures = 0;
  bool degraded = false;
  std::uint64_t degradations = 0;   // times it became degraded (process isolation: it may recover)
  std::string last_error;
  std::vector<double> latencies_ms;  // every call
};

class MonitorRunner {
 public:
  MonitorRunner(plugin::MonitorInstance& instance, MonitorSchedule schedule, int max_failures);

  const std::string& name() const { return instance_.name(); }
  const MonitorSchedule& schedule() const { return schedule_; }
  plugin::MonitorInstance& instance() { return instance_; }
  const plugin::MonitorInstance& instance() const { return instance_; }

  // Whether to call on this tick; counts the reason when not. `t` in seconds.
  bool due(const source::FrameSet& frames, double t, const world::WorldModel& world);

  // Calls on_frame for each wanted stream of `frames`; records latency and failures.
  // Returns false when the call failed. Worker thread; never throws.
  bool call(const source::FrameSet& frames);

  // Switched off by an operator (REST): never due until switched on again.
  void set_enabled(bool enabled) { enabled_.store(enabled); }
  bool enabled() const { return enabled_.load(); }

  bool busy() const { return busy_.load(); }
  void set_busy(bool busy) { busy_.store(busy); }
  // Latency mode: busy until this media time.
  void set_busy_until(double t) { busy_until_ = t; }
  double busy_until() const { return busy_until_; }

  MonitorHealth health() const;
  // The counters only (no latency list): cheap enough to publish every cycle.
  nlohmann::json status_json() const;
  // A moving average of call latency in ms (infinite before the first call). Monitors
  // that are this cheap run on the cycle thread: a pool hand-off would cost more.
  double typical_ms() const { return typical_ms_.load(); }
  // Delivers an event if the plugin takes events; failures count like frame failures.
  // While a call is in flight the event waits for the next call (see above).
  void deliver_event(const nlohmann::json& event);

  // Steady-clock ns when the call in flight started; 0 when none is.
  std::int64_t in_flight_ns() const { return in_flight_ns_.load(); }
  // Leaves a call in flight behind: degraded with `reason`, never due again. The call's
  // instance stays locked until it returns, so the host must not call into it (or stop
  // and destroy it) before then: abandoned() tells.
  void abandon(const std::string& reason);
  bool abandoned() const { return abandoned_.load(); }

 private:
  void record(bool ok, double ms, const std::string& error);
  void mark_degraded(const std::string& why);  // mutex_ held
  void send_event(const std::string& event_json);
  void flush_events();

  plugin::MonitorInstance& instance_;
  MonitorSchedule schedule_;
  int max_failures_;
  std::uint64_t ticks_seen_ = 0;
  std::optional<double> last_run_t_;
  std::atomic<bool> busy_{false};
  std::atomic<bool> enabled_{true};
  double busy_until_ = -1.0;
  std::atomic<double> typical_ms_{1e300};
  std::atomic<std::int64_t> in_flight_ns_{0};
  std::atomic<bool> abandoned_{false};
  std::mutex events_mutex_;
  std::vector<std::string> queued_events_;  // arrived while a call was in flight
  mutable std::mutex mutex_;
  MonitorHealth health_;
  // Degraded by a fault of its isolated runner: due again when a restart is (the call
  // restarts it), and no longer degraded once a call succeeds.
  bool fault_degraded_ = false;
};

// p in [0, 100]; nearest-rank percentile of `values` (0 when empty).
double percentile(std::vector<double> values, double p);

}  // namespace aura::runtime
