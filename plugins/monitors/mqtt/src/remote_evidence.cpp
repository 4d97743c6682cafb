#include "auraplug/mqtt/remote_evidence.hpp"

#include <algorithm>
#include <cmath>

namespace aura::mqtt_monitor {

namespace {

std::string last_level(const std::string& topic) {
  const auto slash = topic.rfind('/');
  return slash == std::string::npos ? topic : topic.substr(slash + 1);
}

}  // namespace

double RemoteEvidence::offset_for(const std::string& sender, double delay_s, std::string& source) {
  if (config_.clock_offset_s) {
    source = "fixed";
    return *config_.clock_offset_s;
  }
  if (const auto synced = synced_.find(sender); synced != synced_.end()) {
    source = "sync";
    return synced->second;
  }
  source = "arrival";
  auto& window = delays_[sender];
  window.push_back(delay_s);
  while (window.size() > static_cast<std::size_t>(std::max(1, config_.offset_window))) window.pop_front();
  return *std::min_element(window.begin(), window.end());
}

Verdict RemoteEvidence::take(const std::string& topic, const std::string& payload, double arrival_unix_s) {
  Verdict v;
  v.sender = last_level(topic);
  SenderStats& stats = senders_[v.sender];
  const auto refuse = [&](std::string why) {
    ++stats.refused_invalid;
    v.refusal = "topic '" + topic + "': " + why;
    return v;
  };
  nlohmann::json message = nlohmann::json::parse(payload, nullptr, false);
  if (message.is_discarded()) return refuse("not JSON (expected an evidence object with \"sent_unix_s\")");
  if (!message.is_object()) return refuse(std::string("found a JSON ") + message.type_name() + ", expected an object");
  const auto sent = message.find("sent_unix_s");
  if (sent == message.end() || !sent->is_number())
    return refuse("\"sent_unix_s\" is missing or not a number (the sender's Unix time in seconds)");
  const double sent_s = sent->get<double>();
  if (!std::isfinite(sent_s) || sent_s <= 0) return refuse("\"sent_unix_s\" must be a positive Unix time");
  message.erase(sent);
  if (message.empty()) return refuse("no evidence besides \"sent_unix_s\"");

  const double delay_s = arrival_unix_s - sent_s;
  v.offset_s = offset_for(v.sender, delay_s, stats.offset_source);
  v.age_s = delay_s - v.offset_s;
  stats.clock_offset_s = v.offset_s;
  stats.last_age_s = v.age_s;
  if (v.age_s > config_.max_age_s) {
    ++stats.refused_old;
    v.refusal = "topic '" + topic + "': evidence is " + std::to_string(v.age_s) + " s old after the sender's clock offset of " +
                std::to_string(v.offset_s) + " s, over max_age_s " + std::to_string(config_.max_age_s);
    return v;
  }
  ++stats.accepted;
  v.patch = std::move(message);
  return v;
}

nlohmann::json RemoteEvidence::status() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [sender, s] : senders_)
    out[sender] = {{"clock_offset_s", s.clock_offset_s}, {"offset_source", s.offset_source},
                   {"last_age_s", s.last_age_s}, {"accepted", s.accepted},
                   {"refused_old", s.refused_old}, {"refused_invalid", s.refused_invalid}};
  return out;
}

}  // namespace aura::mqtt_monitor
