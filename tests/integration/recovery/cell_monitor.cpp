// The recovery test's cell monitor: it completes the step "prepare" on its first frame and
// sets person_in_cell from the utterances "person enters" / "person leaves" (typed through
// the runtime's Utterance command), as a light curtain would.
#include <aura/plugin.hpp>

#include <string>

namespace {

class CellMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "recovery_cell";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "completes prepare, reports person_in_cell (recovery test)";
  static constexpr const char* kConfigSchema = R"({"type": "object", "additionalProperties": false})";
  CellMonitor(aura::sdk::Host host, std::string_view) : Monitor(host) {}

  void on_frame(const aura::sdk::Frame&) override {
    if (prepared_) return;
    prepared_ = true;
    aura::sdk::check(host().emit_evidence(R"({"steps": {"prepare": "completed"}})"), "emit_evidence");
  }
  void on_event(std::string_view event) override {
    if (event.find("\"utterance\"") == std::string_view::npos) return;
    if (event.find("person enters") != std::string_view::npos)
      aura::sdk::check(host().emit_evidence(R"({"state": {"person_in_cell": true}})"), "emit_evidence");
    else if (event.find("person leaves") != std::string_view::npos)
      aura::sdk::check(host().emit_evidence(R"({"state": {"person_in_cell": false}})"), "emit_evidence");
  }

 private:
  bool prepared_ = false;
};

}  // namespace

AURA_PLUGIN(CellMonitor)
