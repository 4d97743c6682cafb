#include "auraplug/mqtt/config.hpp"

#include <cstdlib>
#include <stdexcept>

namespace aura::mqtt_monitor {

std::vector<std::string> Config::topic_filters() const {
  std::vector<std::string> out;
  for (const std::string& m : monitors) out.push_back(prefix + "/" + cell + "/evidence/" + m);
  return out;
}

std::vector<std::string> Config::pong_filters() const {
  std::vector<std::string> out;
  for (const std::string& m : monitors) out.push_back(prefix + "/" + cell + "/clock/pong/" + m);
  return out;
}

namespace {

mqtt::Tls parse_tls(const nlohmann::json& tls, const std::filesystem::path& task_dir) {
  const auto file = [&](const char* field) {
    if (!tls.contains(field)) return std::string();
    const std::filesystem::path path = tls[field].get<std::string>();
    return (path.is_relative() ? task_dir / path : path).string();
  };
  mqtt::Tls t{file("ca_file"), file("cert_file"), file("key_file"), tls.value("insecure", false)};
  if (const auto problem = mqtt::check_tls(t))
    throw std::runtime_error("config /tls/" + problem->field + ": " + problem->message);
  return t;
}

}  // namespace

Config parse_config(const nlohmann::json& config, const std::filesystem::path& task_dir) {
  Config c;
  c.broker.host = config.value("host", c.broker.host);
  c.broker.port = config.value("port", c.broker.port);
  c.broker.username = config.value("username", std::string());
  c.broker.password = config.value("password", std::string());
  c.broker.client_id = config.value("client_id", std::string());
  if (config.contains("password_env")) {
    const std::string name = config["password_env"].get<std::string>();
    const char* value = std::getenv(name.c_str());
    if (value == nullptr)
      throw std::runtime_error("config /password_env: the environment variable " + name + " is not set");
    if (!c.broker.password.empty())
      throw std::runtime_error("config: give \"password\" or \"password_env\", not both");
    c.broker.password = value;
  }
  if (!c.broker.password.empty() && c.broker.username.empty())
    throw std::runtime_error("config /username: a password needs a username");
  if (config.contains("tls")) c.broker.tls = parse_tls(config["tls"], task_dir);
  c.prefix = config.value("prefix", c.prefix);
  if (c.prefix.back() == '/') c.prefix.pop_back();
  if (c.prefix.empty()) throw std::runtime_error("config /prefix: found \"/\", expected a topic prefix such as \"aura\"");
  c.cell = config.at("cell").get<std::string>();
  if (config.contains("monitors")) c.monitors = config["monitors"].get<std::vector<std::string>>();
  c.qos = config.value("qos", c.qos);
  c.evidence.max_age_s = config.value("max_age_s", c.evidence.max_age_s);
  c.evidence.offset_window = config.value("offset_window", c.evidence.offset_window);
  if (config.contains("clock_offset_s")) c.evidence.clock_offset_s = config["clock_offset_s"].get<double>();
  c.connect_grace_s = config.value("connect_grace_s", c.connect_grace_s);
  c.status_every_s = config.value("status_every_s", c.status_every_s);
  if (config.contains("clock_sync")) {
    const nlohmann::json& sync = config["clock_sync"];
    ClockSyncConfig k;
    k.every_s = sync.value("every_s", k.every_s);
    k.window = sync.value("window", k.window);
    k.max_delay_s = sync.value("max_delay_s", k.max_delay_s);
    if (c.evidence.clock_offset_s)
      throw std::runtime_error("config /clock_sync: a fixed clock_offset_s is set; give one or the other");
    c.clock_sync = k;
  }
  return c;
}

}  // namespace aura::mqtt_monitor
