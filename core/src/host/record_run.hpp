// record_run.hpp (private to aura_host) -- aura-host ... --record DIR [--record-wrist SPEC].
//
// start_recording() makes the run's recorder (aura/record/recorder_tap.hpp), or says why it
// cannot on `err` and returns null: a recording that cannot start never stops the run.
// report_recording() prints what was recorded, and the error that stopped it.
#pragma once

#include <memory>
#include <ostream>

#include "aura/host/host_run.hpp"
#include "aura/record/recorder_tap.hpp"

namespace aura::host {

std::shared_ptr<record::RecorderTap> start_recording(const HostRunOptions& options, std::ostream& err);
void report_recording(const record::RecorderTap& recorder, std::ostream& out, std::ostream& err);

}  // namespace aura::host
