// Fuzzes what arrives from a broker: the payloads other machines publish. The first byte
// picks the reader, the rest is the payload:
//   0  remote evidence (the mqtt monitor's RemoteEvidence::take)
//   1  a clock pong (ClockSync::take_pong), answering the ping just sent or not
//   2  a cell's status, 3 a decision, 4 a snapshot (aura-site's CellBook::add)
// Any bytes are accepted or refused with a reason: evidence is a patch without
// "sent_unix_s" or a refusal, a taken pong gives a finite offset and a non-negative delay,
// and the cell book always renders. Nothing may throw.
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "aura/site/cell_book.hpp"
#include "auraplug/mqtt/clock_sync.hpp"
#include "auraplug/mqtt/remote_evidence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static aura::mqtt_monitor::RemoteEvidence evidence(aura::mqtt_monitor::RemoteEvidenceConfig{});
  static aura::mqtt_monitor::ClockSync sync(aura::mqtt_monitor::ClockSyncConfig{0.0, 4, 0.5});
  static aura::site::CellBook book(aura::site::CellBookOptions{});
  static double now = 1766630400.0;
  if (size == 0) return 0;
  const std::string payload(reinterpret_cast<const char*>(data) + 1, size - 1);
  now += 0.01;
  switch (data[0] % 5) {
    case 0: {
      const auto v = evidence.take("aura/cell_a/evidence/fuzz", payload, now);
      if (v.patch ? v.patch->contains("sent_unix_s") : v.refusal.empty()) __builtin_trap();
      (void)evidence.status().dump();
      break;
    }
    case 1: {
      (void)sync.ping_due(now);
      const std::string refusal = sync.take_pong("fuzz", payload, now + 0.001);
      if (const auto est = sync.estimate("fuzz"); refusal.empty() && (!est || !std::isfinite(est->offset_s) ||
                                                                       !(est->delay_s >= 0.0)))
        __builtin_trap();
      (void)sync.status().dump();
      break;
    }
    default: {
      static const char* const kLeaves[] = {"status", "decisions", "snapshot"};
      aura::mqtt::Message m;
      m.topic = std::string("aura/cell_") + static_cast<char>('a' + data[0] % 3) + "/" + kLeaves[data[0] % 5 - 2];
      m.payload = payload;
      const auto t = std::chrono::steady_clock::now();
      book.add(m, t);
      (void)book.cells_json(t).dump();
      break;
    }
  }
  return 0;
}
