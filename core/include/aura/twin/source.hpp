// aura/twin/source.hpp -- the workspace twin as a FrameSource ("twin[:key=value,...]").
//
// Spec keys (comma-separated, all optional): seed=N, fps=F, size=WxH, robot=follow|expert|none,
// script=FILE (default <task>/twin.json). Each next() advances the twin one tick and returns
// its rendered "workspace" frame with the tick's events (step_state ground truth for the
// replay monitor, the human's utterances); the source ends `tail_s` after the terminal step.
// observe() mirrors the host's robot into the twin (follow mode): a new run id starts that
// skill on the twin's arm at the run's start time; a run that ended other than succeeded
// stops it. ground_truth() is the twin's annotations (its expert track) so far.
#pragma once

#include <memory>
#include <string>

#include "aura/source/registry.hpp"
#include "aura/task/task.hpp"
#include "aura/twin/renderer.hpp"
#include "aura/twin/person_view.hpp"
#include "aura/twin/twin.hpp"

namespace aura::twin {

struct TwinSpec {
  TwinOptions options;
  std::optional<std::filesystem::path> script;
};

// Parses "twin" or "twin:seed=7,fps=5,size=320x180,robot=follow". Throws std::runtime_error
// naming the key and what was expected.
TwinSpec parse_twin_spec(const std::string& spec);

class TwinSource final : public source::FrameSource {
 public:
  TwinSource(const task::Task& task, Script script, TwinOptions options, std::string location);

  std::optional<source::FrameSet> next() override;
  const source::SourceInfo& info() const override { return info_; }
  void observe(const source::RobotObservation& observation) override;
  // robot=expert: the person's side only, as an episode records it (person_view.hpp).
  std::optional<nlohmann::json> ground_truth() const override {
    return person_ ? person_->annotations(twin_.annotations()) : twin_.annotations();
  }

  Twin& twin() { return twin_; }

 private:
  Twin twin_;
  std::optional<PersonView> person_;
  Renderer renderer_;
  source::SourceInfo info_;
  std::uint64_t mirrored_run_ = 0;
};

// The "twin" scheme's factory. Throws std::runtime_error (a bad spec, no task) or
// DiagnosticError (a bad twin.json).
std::unique_ptr<source::FrameSource> open_twin_source(const std::string& spec, const task::Task* task);

// Registers the "twin" scheme (open_twin_source with the options' task). The composition
// root calls it once per registry (aura::host::register_sources); twin registers nothing
// on its own.
void register_twin_sources(source::SourceRegistry& registry);

}  // namespace aura::twin
