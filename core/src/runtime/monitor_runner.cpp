#include "aura/runtime/monitor_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace aura::runtime {

namespace {

std::runtime_error bad_capability(const std::string& instance, const std::string& what) {
  return std::runtime_error("monitor '" + instance + "': capabilities: " + what);
}

// Capabilities a plugin declares (plugin.h): every_n_frames, every_s, slow, gate, streams,
// latency_s, deadline_s, typed_input.
void apply_capabilities(const std::string& instance, const nlohmann::json& caps, MonitorSchedule& s) {
  if (!caps.is_object()) throw bad_capability(instance, "expected a JSON object");
  for (const auto& [key, value] : caps.items()) {
    if (key == "every_n_frames") {
      if (!value.is_number_integer() || value.get<int>() < 1)
        throw bad_capability(instance, "every_n_frames must be an integer >= 1");
      s.every_n_frames = value.get<int>();
    } else if (key == "every_s") {
      if (!value.is_number() || !(value.get<double>() > 0))
        throw bad_capability(instance, "every_s must be a number > 0");
      s.every_s = value.get<double>();
    } else if (key == "slow") {
      if (!value.is_boolean()) throw bad_capability(instance, "slow must be a boolean");
      s.slow = value.get<bool>();
    } else if (key == "gate") {
      if (!value.is_string()) throw bad_capability(instance, "gate must be a string");
      s.gate = value.get<std::string>();
    } else if (key == "latency_s" || key == "deadline_s") {
      if (!value.is_number() || value.get<double>() < 0)
        throw bad_capability(instance, key + " must be a number >= 0");
      (key == "latency_s" ? s.latency_s : s.deadline_s) = value.get<double>();
    } else if (key == "typed_input") {
      if (!value.is_boolean()) throw bad_capability(instance, "typed_input must be a boolean");
      s.typed_input = value.get<bool>();
    } else if (key == "recovers") {
      if (!value.is_boolean()) throw bad_capability(instance, "recovers must be a boolean");
      s.recovers = value.get<bool>();
    } else if (key == "streams") {
      if (!value.is_array() || value.empty())
        throw bad_capability(instance, "streams must be a non-empty array of strings");
      s.streams.clear();
      for (const auto& stream : value) {
        if (!stream.is_string()) throw bad_capability(instance, "streams must hold strings");
        s.streams.push_back(stream.get<std::string>());
      }
    } else if (key.rfind("x-", 0) != 0) {
      throw bad_capability(instance, "unknown field \"" + key +
                                         "\" (allowed: every_n_frames, every_s, slow, gate, "
                                         "latency_s, deadline_s, streams, typed_input, recovers)");
    }
  }
}

bool truthy(const world::Value& v) {
  const std::string text = v.to_string();
  return !(text.empty() || text == "false" || text == "0" || text == "unknown" || text == "null");
}

// Looks a gate up: a world field path, or "extensions.<a>.<b>..." into the extensions.
std::optional<bool> gate_open(const std::string& gate, const world::WorldModel& world) {
  if (auto value = world.value(gate)) return truthy(*value);
  constexpr std::string_view prefix = "extensions.";
  if (gate.rfind(prefix, 0) != 0) return std::nullopt;
  const nlohmann::json* node = &world.extensions();
  std::string rest = gate.substr(prefix.size());
  while (!rest.empty()) {
    const auto dot = rest.find('.');
    const std::string key = rest.substr(0, dot);
    if (!node->is_object() || !node->contains(key)) return std::nullopt;
    node = &(*node)[key];
    rest = dot == std::string::npos ? std::string() : rest.substr(dot + 1);
  }
  if (node->is_boolean()) return node->get<bool>();
  if (node->is_number()) return node->get<double>() != 0.0;
  return std::nullopt;
}

}  // namespace

MonitorSchedule resolve_schedule(const task::PluginUse& use,
                                 const std::optional<nlohmann::json>& capabilities) {
  MonitorSchedule s;
  if (capabilities) apply_capabilities(use.name, *capabilities, s);
  if (use.every_n_frames) s.every_n_frames = *use.every_n_frames;
  if (use.every_s) s.every_s = *use.every_s;
  if (use.slow) s.slow = *use.slow;
  if (use.gate) s.gate = *use.gate;
  s.fatal_when_degraded = use.fatal_when_degraded;
  s.safety_critical = use.safety_critical;
  s.priority = use.priority;
  return s;
}

MonitorRunner::MonitorRunner(plugin::MonitorInstance& instance, MonitorSchedule schedule, int max_failures)
    : instance_(instance), schedule_(std::move(schedule)), max_failures_(max_failures) {}

bool MonitorRunner::due(const source::FrameSet& frames, double t, const world::WorldModel& world) {
  const std::uint64_t tick = ticks_seen_++;
  std::lock_guard lock(mutex_);
  if (!enabled_.load()) return false;
  if (health_.degraded && !(schedule_.recovers && !abandoned_.load())) {
    const auto isolation = fault_degraded_ ? instance_.isolation() : std::nullopt;
    if (!isolation || !isolation->retry_due) return false;
  }
  const bool has_stream = std::any_of(frames.frames.begin(), frames.frames.end(), [&](const source::StreamFrame& f) {
    return std::find(schedule_.streams.begin(), schedule_.streams.end(), f.stream) != schedule_.streams.end();
  });
  if (!has_stream) return false;
  if (schedule_.every_s) {
    if (last_run_t_ && t - *last_run_t_ < *schedule_.every_s - 1e-9) {
      ++health_.skipped_rate;
      return false;
    }
  } else if (tick % static_cast<std::uint64_t>(schedule_.every_n_frames) != 0) {
    ++health_.skipped_rate;
    return false;
  }
  if (schedule_.gate) {
    const auto open = gate_open(*schedule_.gate, world);
    if (open && !*open) {
      ++health_.skipped_gate;
      return false;
    }
  }
  if (busy_.load() || t < busy_until_) {
    ++health_.dropped_busy;
    return false;
  }
  last_run_t_ = t;
  return true;
}

bool MonitorRunner::call(const source::FrameSet& frames) {
  if (abandoned_.load()) return false;  // a call queued before its monitor was left behind
  const auto start = std::chrono::steady_clock::now();
  in_flight_ns_.store(std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count());
  flush_events();
  std::string error;
  try {
    for (const source::StreamFrame& f : frames.frames) {
      if (std::find(schedule_.streams.begin(), schedule_.streams.end(), f.stream) == schedule_.streams.end())
        continue;
      plugin::FrameView view;
      view.width = static_cast<std::uint32_t>(f.image.cols);
      view.height = static_cast<std::uint32_t>(f.image.rows);
      view.stride = static_cast<std::uint32_t>(f.image.step[0]);
      view.pixel_format = AURA_PIXEL_BGR8;
      view.timestamp_ns = frames.t_ns;
      view.sequence = f.sequence;
      view.stream = f.stream;
      view.data = f.image.data;
      instance_.on_frame(view);
    }
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown exception";
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  record(error.empty(), ms, error);
  in_flight_ns_.store(0);
  if (!abandoned_.load()) flush_events();
  return error.empty();
}

void MonitorRunner::deliver_event(const nlohmann::json& event) {
  if (abandoned_.load()) return;
  std::string text = event.dump();
  {
    std::lock_guard lock(events_mutex_);
    if (in_flight_ns_.load() != 0) {
      queued_events_.push_back(std::move(text));
      return;
    }
  }
  send_event(text);
}

void MonitorRunner::flush_events() {
  std::vector<std::string> events;
  {
    std::lock_guard lock(events_mutex_);
    events.swap(queued_events_);
  }
  for (const auto& e : events) send_event(e);
}

void MonitorRunner::send_event(const std::string& event_json) {
  std::string error;
  try {
    instance_.on_event(event_json);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!error.empty()) record(false, 0.0, error);
}

void MonitorRunner::mark_degraded(const std::string& why) {
  health_.degraded = true;
  ++health_.degradations;
  health_.last_error = why;
}

void MonitorRunner::abandon(const std::string& reason) {
  abandoned_.store(true);
  std::lock_guard lock(mutex_);
  ++health_.stale;
  mark_degraded(reason);
  health_.last_error = reason;
  spdlog::error("monitor '{}': {}; the loop goes on without it", name(), reason);
}

void MonitorRunner::record(bool ok, double ms, const std::string& error) {
  const double typical = typical_ms_.load();
  typical_ms_.store(typical > 1e299 ? ms : 0.8 * typical + 0.2 * ms);
  std::lock_guard lock(mutex_);
  ++health_.calls;
  health_.latencies_ms.push_back(ms);
  if (schedule_.deadline_s && ms > *schedule_.deadline_s * 1000.0) {
    ++health_.stale;
    spdlog::warn("monitor '{}': result took {:.1f} ms, past its {:.1f} ms deadline: marked stale",
                 name(), ms, *schedule_.deadline_s * 1000.0);
  }
  if (ok) {
    health_.consecutive_failures = 0;
    if (fault_degraded_) {
      fault_degraded_ = false;
      health_.degraded = false;
      spdlog::warn("monitor '{}' recovered: its isolated runner was restarted and the call succeeded", name());
    } else if (health_.degraded && schedule_.recovers && !abandoned_.load()) {
      health_.degraded = false;
      spdlog::warn("monitor '{}' recovered: a call succeeded after '{}'", name(), health_.last_error);
    }
    return;
  }
  ++health_.failures;
  ++health_.consecutive_failures;
  health_.last_error = error;
  spdlog::warn("monitor '{}' failed ({} in a row): {}", name(), health_.consecutive_failures, error);
  if (const auto isolation = instance_.isolation(); isolation && isolation->down) {
    // A fault of its runner (crash, abort, deadline, memory): degraded at once.
    if (!health_.degraded) mark_degraded(error);
    fault_degraded_ = !isolation->gave_up;
    return;
  }
  if (!health_.degraded && health_.consecutive_failures >= max_failures_) {
    mark_degraded(error);
    spdlog::error("monitor '{}' is degraded after {} failures in a row; the loop goes on without it{}",
                  name(), health_.consecutive_failures,
                  schedule_.fatal_when_degraded ? " (fatal_when_degraded: the run stops)" : "");
  }
}

nlohmann::json MonitorRunner::status_json() const {
  std::lock_guard lock(mutex_);
  const double typical = typical_ms_.load();
  return {{"enabled", enabled_.load()},
          {"slow", schedule_.slow},
          {"busy", busy_.load()},
          {"degraded", health_.degraded},
          {"calls", health_.calls},
          {"failures", health_.failures},
          {"stale", health_.stale},
          {"dropped_busy", health_.dropped_busy},
          {"typical_latency_ms", typical > 1e299 ? nlohmann::json() : nlohmann::json(typical)},
          {"last_error", health_.last_error}};
}

MonitorHealth MonitorRunner::health() const {
  std::lock_guard lock(mutex_);
  return health_;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(values.size()));
  const auto index = static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(values.size()))) - 1;
  return values[index];
}

}  // namespace aura::runtime
