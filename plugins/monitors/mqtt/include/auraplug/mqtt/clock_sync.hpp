// auraplug/mqtt/clock_sync.hpp -- request/response clock synchronisation with the remote
// monitors (docs/distributed.md, "Clock offset"): NTP's on-wire exchange over MQTT.
//
// The mqtt monitor publishes <prefix>/<cell>/clock/ping {"id", "t0"} (t0: its wall clock,
// Unix seconds) every `every_s`; a remote monitor answers on
// <prefix>/<cell>/clock/pong/<monitor> {"id", "t0" (echoed), "t1" (its clock when the ping
// arrived), "t2" (its clock when it answered)}; the pong arrives at t3. Per exchange:
//   offset = ((t0 - t1) + (t3 - t2)) / 2    the host's clock minus the sender's
//   delay  = (t3 - t0) - (t2 - t1)          the round trip's time on the wire
// The offset is wrong by at most delay / 2 (all of an asymmetry on one leg). Per sender,
// the exchange with the smallest delay among its last `window` is the estimate (NTP's
// clock filter). A pong for no ping of ours (another id, another t0: a replay), with
// t2 < t1, or slower than `max_delay_s` (queued by the broker) is refused with a reason.
// Value type; THREAD: not synchronized, the caller serializes.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::mqtt_monitor {

struct ClockSyncConfig {
  double every_s = 1.0;
  int window = 8;
  double max_delay_s = 0.5;
};

struct ClockSample {
  double offset_s = 0.0;  // host - sender
  double delay_s = 0.0;
};

class ClockSync {
 public:
  explicit ClockSync(ClockSyncConfig config) : config_(config) {}

  // The ping to publish at host time `now_unix_s`, when one is due.
  std::optional<std::string> ping_due(double now_unix_s);
  // A pong of `sender` arrived at `arrival_unix_s`: "" when taken, else why not.
  std::string take_pong(const std::string& sender, const std::string& payload, double arrival_unix_s);
  // The sender's estimate: the smallest-delay exchange of its window; none before its first.
  std::optional<ClockSample> estimate(const std::string& sender) const;
  // {"<sender>": {"offset_s", "delay_s", "exchanges", "refused"}}
  nlohmann::json status() const;

 private:
  struct Sender {
    std::deque<ClockSample> window;
    std::uint64_t exchanges = 0;
    std::uint64_t refused = 0;
  };

  ClockSyncConfig config_;
  std::uint64_t next_id_ = 1;
  std::optional<double> last_ping_s_;
  std::map<std::uint64_t, double> pings_;  // id -> t0 of the last `window` pings
  std::map<std::string, Sender> senders_;
};

}  // namespace aura::mqtt_monitor
