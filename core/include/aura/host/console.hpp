// aura/host/console.hpp -- the process side of a run: what aura-host shows on its console
// while a run goes, and the stop request its signals set.
//
//  - console_writers(): decisions with their one-line traces on stdout (flushed per line),
//    offline progress on stderr. A closed stdout fails these writes quietly (SIGPIPE is
//    ignored by install_signal_handlers and by the apps' first line).
//  - signal_stop(): the process's one StopRequest; pass it as RunOptions::stop.
//  - install_signal_handlers(): SIGINT/SIGTERM set signal_stop() (with the signal's number,
//    so the run exits 128 + signal); SIGPIPE is ignored. Idempotent.
#pragma once

#include "aura/runtime/run_options.hpp"
#include "aura/runtime/stop_request.hpp"

namespace aura::host {

runtime::RunConsole console_writers();
runtime::StopRequest& signal_stop();
void install_signal_handlers();

}  // namespace aura::host
