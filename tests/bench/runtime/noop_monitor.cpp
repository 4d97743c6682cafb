// A monitor that does nothing: what remains of a cycle is the framework's own cost.
#include <aura/plugin.hpp>

class NoopMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "bench_noop";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "does nothing (runtime benchmark)";
  static constexpr const char* kConfigSchema = R"({"type": "object"})";
  NoopMonitor(aura::sdk::Host host, std::string_view) : Monitor(host) {}
  void on_frame(const aura::sdk::Frame&) override {}
};

AURA_PLUGIN(NoopMonitor)
