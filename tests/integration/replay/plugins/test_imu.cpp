// A wrist-IMU monitor for the field-owners test: on every frame it reports one boolean state
// variable, true while the frame's time is inside one of its configured bursts.
#include <aura/plugin.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace {

class WristImu final : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "test_imu";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "reports a sudden-motion flag during configured bursts (test)";
  static constexpr const char* kConfigSchema = R"({
    "type": "object", "additionalProperties": false, "required": ["variable"],
    "properties": {
      "variable": {"type": "string", "minLength": 1},
      "bursts": {"type": "array", "items": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}}}
    }})";

  WristImu(aura::sdk::Host host, std::string_view config) : Monitor(host) {
    const nlohmann::json parsed = nlohmann::json::parse(config);
    variable_ = parsed.at("variable").get<std::string>();
    for (const auto& burst : parsed.value("bursts", nlohmann::json::array()))
      bursts_.emplace_back(burst[0].get<double>(), burst[1].get<double>());
  }

  void on_frame(const aura::sdk::Frame& frame) override {
    const double t = static_cast<double>(frame.timestamp_ns) / 1e9;
    bool moving = false;
    for (const auto& [from, to] : bursts_) moving = moving || (t >= from - 1e-9 && t < to - 1e-9);
    aura::sdk::check(host().emit_evidence(nlohmann::json{{"state", {{variable_, moving}}}}.dump()), "emit_evidence");
  }

 private:
  std::string variable_;
  std::vector<std::pair<double, double>> bursts_;
};

}  // namespace

AURA_PLUGIN(WristImu)
