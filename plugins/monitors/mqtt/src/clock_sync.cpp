#include "auraplug/mqtt/clock_sync.hpp"

#include <algorithm>
#include <cmath>

namespace aura::mqtt_monitor {

std::optional<std::string> ClockSync::ping_due(double now_unix_s) {
  if (last_ping_s_ && now_unix_s - *last_ping_s_ < config_.every_s) return std::nullopt;
  last_ping_s_ = now_unix_s;
  const std::uint64_t id = next_id_++;
  pings_[id] = now_unix_s;
  while (pings_.size() > static_cast<std::size_t>(std::max(1, config_.window))) pings_.erase(pings_.begin());
  return nlohmann::json{{"id", id}, {"t0", now_unix_s}}.dump();
}

std::string ClockSync::take_pong(const std::string& sender, const std::string& payload, double arrival_unix_s) {
  Sender& s = senders_[sender];
  const auto refuse = [&](const std::string& why) {
    ++s.refused;
    return "clock pong from '" + sender + "': " + why;
  };
  const nlohmann::json pong = nlohmann::json::parse(payload, nullptr, false);
  if (!pong.is_object()) return refuse("not a JSON object (expected {\"id\", \"t0\", \"t1\", \"t2\"})");
  for (const char* key : {"id", "t0", "t1", "t2"})
    if (!pong.contains(key) || !pong[key].is_number()) return refuse(std::string("\"") + key + "\" is missing or not a number");
  const auto ping = pong["id"].is_number_unsigned() ? pings_.find(pong["id"].get<std::uint64_t>()) : pings_.end();
  if (ping == pings_.end() || ping->second != pong["t0"].get<double>())
    return refuse("it answers no recent ping of this cell (id " + pong["id"].dump() + ", t0 " + pong["t0"].dump() + ")");
  const double t0 = ping->second, t1 = pong["t1"].get<double>(), t2 = pong["t2"].get<double>(), t3 = arrival_unix_s;
  pings_.erase(ping);  // one answer per ping
  if (!std::isfinite(t1) || !std::isfinite(t2) || t2 < t1) return refuse("\"t2\" (sent) is before \"t1\" (received)");
  const ClockSample sample{((t0 - t1) + (t3 - t2)) / 2.0, (t3 - t0) - (t2 - t1)};
  if (sample.delay_s > config_.max_delay_s)
    return refuse("the round trip took " + std::to_string(sample.delay_s) + " s on the wire, over max_delay_s " +
                  std::to_string(config_.max_delay_s));
  s.window.push_back(sample);
  while (s.window.size() > static_cast<std::size_t>(std::max(1, config_.window))) s.window.pop_front();
  ++s.exchanges;
  return "";
}

std::optional<ClockSample> ClockSync::estimate(const std::string& sender) const {
  const auto it = senders_.find(sender);
  if (it == senders_.end() || it->second.window.empty()) return std::nullopt;
  return *std::min_element(it->second.window.begin(), it->second.window.end(),
                           [](const ClockSample& a, const ClockSample& b) { return a.delay_s < b.delay_s; });
}

nlohmann::json ClockSync::status() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [sender, s] : senders_) {
    const auto best = estimate(sender);
    out[sender] = {{"offset_s", best ? nlohmann::json(best->offset_s) : nlohmann::json()},
                   {"delay_s", best ? nlohmann::json(best->delay_s) : nlohmann::json()},
                   {"exchanges", s.exchanges},
                   {"refused", s.refused}};
  }
  return out;
}

}  // namespace aura::mqtt_monitor
