// aura/host/spacemouse_bridge.hpp -- aura-host --spacemouse: a SpaceMouse (libspnav,
// aura/teleop/spacemouse.hpp) as the teleoperation device of a run (docs/teleop.md).
//
// Every reading goes to RuntimeControl::teleop_input from the SpaceMouse's reader thread
// (the deadman is the daemon connection: a lost connection sends deadman false, which stops
// the arm before the callback returns). Readings while teleoperation is off are dropped
// (said once each time it goes off). Buttons, on press:
//   button 0: the gripper toggles (closed <-> open), sent with the next reading;
//   button 1: the labeled intervention toggles (Teleop label_toggle): an open one ends, else
//             the skill of the last label (POST /api/teleop/label, /label SKILL on --stdin)
//             starts again; the runtime logs the outcome.
// THREAD: construct and destroy on one thread; the work is on the SpaceMouse's thread.
#pragma once

#include <memory>

#include "aura/runtime/runtime_control.hpp"
#include "aura/teleop/spacemouse.hpp"

namespace aura::host {

class SpaceMouseBridge {
 public:
  // Throws std::runtime_error when spacenavd cannot be reached (the SpaceMouse's message).
  SpaceMouseBridge(teleop::SpaceMouseConfig config, runtime::RuntimeControl& control);
  ~SpaceMouseBridge();

  const teleop::SpaceMouse& device() const { return *mouse_; }

 private:
  void update(const teleop::SpaceMouseUpdate& u);

  runtime::RuntimeControl& control_;
  double gripper_ = 0.0;          // the closure button 0 last asked for
  bool gripper_pending_ = false;  // not yet sent
  bool dropping_ = false;         // readings are dropped (teleoperation off); said once
  std::unique_ptr<teleop::SpaceMouse> mouse_;  // last: its thread goes first
};

}  // namespace aura::host
