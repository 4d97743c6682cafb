// monitor_scheduler.hpp (private to aura_runtime) -- pacing and the monitors of each cycle.
//
// The scheduler paces the source (live: drop a frame that is over a period late; offline:
// optionally sleep to `pace_speed` times media time), delivers each tick's events to the
// monitors (and to the world model, except the types the source marks monitor-only), and
// runs the due monitors: cheap ones inline, the others on its worker pool, awaited with a
// deadline (a call past it is abandoned); slow monitors live run in the background and in
// offline latency mode their evidence is held back until its release time. A stop signal
// seen while waiting calls `on_stop_signal` and abandons every call in flight.
// THREAD: cycle thread, except describe_stall() and any_hung() (any thread).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <boost/asio/thread_pool.hpp>

#include "aura/plugin/task_plugins.hpp"
#include "aura/source/frame_source.hpp"
#include "aura/runtime/monitor_runner.hpp"
#include "aura/runtime/run_clock.hpp"
#include "aura/runtime/run_options.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/runtime/runtime_services.hpp"
#include "aura/task/task.hpp"
#include "aura/world/world_model.hpp"

namespace aura::runtime {

using source::FrameSet;
using source::FrameSource;

struct CallGroup;

class MonitorScheduler {
 public:
  // Schedules every monitor of `plugins`; throws std::runtime_error listing every monitor
  // that cannot be scheduled.
  MonitorScheduler(const task::Task& task, const RunOptions& options, plugin::TaskPlugins& plugins,
                   RuntimeServices& services, world::WorldModel& world, const FrameSource& source,
                   const RunClock& clock, std::function<void()> on_stop_signal);

  // Waits until the frame set is due; false when it is late and dropped (live only).
  bool pace(const FrameSet& frames) const;
  void deliver_events(const FrameSet& frames, double t);
  // One runtime event to every monitor's on_event (robot_speech, robot_speech_end: the
  // sound monitor's echo suppression); not a world-model write.
  void deliver(const nlohmann::json& event);
  void run_monitors(const FrameSet& frames, double t);
  // Submits the held-back evidence whose release time has come.
  void release_deferred(double t);
  // The held-back evidence not yet released (at the end of the run: never committed).
  std::vector<DeferredEvidence> take_deferred() { return std::exchange(deferred_, {}); }
  // Sets the world model's error when a monitor that must not degrade has. Returns why,
  // for each safety_critical monitor that became degraded since the last call: the robot
  // is to be stopped for it.
  std::vector<std::string> check_degraded();
  // "safety-critical monitor '<name>' is degraded" for the first such monitor degraded at
  // the last check_degraded(); nullopt when none was. The runtime starts no motion while it
  // is set.
  const std::optional<std::string>& safety_hold() const { return safety_hold_; }

  // What the cycle is stuck in, for the watchdog.
  std::string describe_stall() const;
  // A monitor whose abandoned call has not returned (it holds a worker and its lock).
  bool any_hung() const;
  // At the end of the run: joins the pool and stops the monitors, except hung ones (left
  // running).
  void stop();
  std::vector<std::string> hung_monitors() const;

  // Operator commands: typed text to the monitor that interprets it (capability
  // "typed_input") or as a raw utterance event; enabling or disabling a monitor.
  CommandResult utterance(const Utterance& c, double t);
  CommandResult set_enabled(const SetMonitorEnabled& c);

  const std::vector<std::unique_ptr<MonitorRunner>>& runners() const { return runners_; }

 private:
  std::optional<double> call_deadline_s(const MonitorRunner& r) const;
  bool may_run_inline(const MonitorRunner& r) const;
  void await_calls(CallGroup& group, const std::vector<MonitorRunner*>& pooled);

  const task::Task& task_;
  const RunOptions& options_;
  plugin::TaskPlugins& plugins_;
  RuntimeServices& services_;
  world::WorldModel& world_;
  const FrameSource& source_;
  const RunClock& clock_;
  std::function<void()> on_stop_signal_;
  std::vector<std::unique_ptr<MonitorRunner>> runners_;
  // worker_threads plus one spare per monitor, so an abandoned call that holds a worker
  // never starves the others. Not joined (released) when a call hangs.
  std::unique_ptr<boost::asio::thread_pool> pool_;
  std::vector<DeferredEvidence> deferred_;
  std::vector<std::uint64_t> degradations_seen_;  // per runner: health().degradations
  std::optional<std::string> safety_hold_;         // check_degraded(): the first degraded safety-critical monitor
};

}  // namespace aura::runtime
