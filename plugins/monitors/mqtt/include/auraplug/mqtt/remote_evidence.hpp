// auraplug/mqtt/remote_evidence.hpp -- what the mqtt monitor does with one message.
//
// A remote monitor publishes on <prefix>/<cell>/evidence/<monitor> a JSON object: the
// evidence patch of plugin.h (state, objects, steps, events, extensions, confidence ...)
// plus "sent_unix_s", the sender's wall clock (seconds since the Unix epoch) when it was
// made. RemoteEvidence turns it into the patch to emit, or a refusal with its reason:
//  - clock offset: per sender (the topic's <monitor>), a fixed `clock_offset_s` when
//    configured; else the one measured by request/response (set_synced_offset,
//    clock_sync.hpp) once the sender has answered a ping; else the minimum of arrival -
//    sent over the last `offset_window` messages (the sender's clock error plus the
//    smallest transit time: a constant lag passes for clock error);
//  - age: arrival - sent - offset; above `max_age_s` the message is refused (queued by a
//    broker during an outage, replayed, or sent by a clock that jumped).
// Value type; THREAD: not synchronized, the caller serializes.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::mqtt_monitor {

struct RemoteEvidenceConfig {
  double max_age_s = 2.0;
  int offset_window = 64;
  std::optional<double> clock_offset_s;  // fixed; estimated when absent
};

struct Verdict {
  std::optional<nlohmann::json> patch;  // set when accepted ("sent_unix_s" removed)
  std::string refusal;                  // why not, when refused
  std::string sender;                   // the topic's last level
  double age_s = 0.0;                   // arrival - sent - offset
  double offset_s = 0.0;                // the offset applied
};

struct SenderStats {
  double clock_offset_s = 0.0;
  std::string offset_source = "arrival";  // "fixed", "sync" or "arrival": where clock_offset_s came from
  double last_age_s = 0.0;
  std::uint64_t accepted = 0;
  std::uint64_t refused_old = 0;
  std::uint64_t refused_invalid = 0;
};

class RemoteEvidence {
 public:
  explicit RemoteEvidence(RemoteEvidenceConfig config) : config_(config) {}

  // One message; `arrival_unix_s` is the host's wall clock when it arrived.
  Verdict take(const std::string& topic, const std::string& payload, double arrival_unix_s);

  // The sender's offset measured by request/response (host clock - sender clock); it
  // replaces the arrival estimate for the sender's next messages.
  void set_synced_offset(const std::string& sender, double offset_s) { synced_[sender] = offset_s; }

  const std::map<std::string, SenderStats>& senders() const { return senders_; }
  // {"<sender>": {"clock_offset_s", "offset_source", "last_age_s", "accepted", "refused_old",
  //  "refused_invalid"}}
  nlohmann::json status() const;

 private:
  double offset_for(const std::string& sender, double delay_s, std::string& source);

  RemoteEvidenceConfig config_;
  std::map<std::string, std::deque<double>> delays_;
  std::map<std::string, SenderStats> senders_;
  std::map<std::string, double> synced_;
};

}  // namespace aura::mqtt_monitor
