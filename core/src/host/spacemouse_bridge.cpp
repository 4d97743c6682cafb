#include "aura/host/spacemouse_bridge.hpp"

#include <spdlog/spdlog.h>

namespace aura::host {

SpaceMouseBridge::SpaceMouseBridge(teleop::SpaceMouseConfig config, runtime::RuntimeControl& control) : control_(control) {
  mouse_ = std::make_unique<teleop::SpaceMouse>(std::move(config), [this](const teleop::SpaceMouseUpdate& u) { update(u); });
  spdlog::info("SpaceMouse: {} at {} (spacenavd protocol {}); teleoperation starts with POST /api/teleop/start or "
               "/teleop start on --stdin",
               mouse_->device(), mouse_->socket(), mouse_->protocol());
}

SpaceMouseBridge::~SpaceMouseBridge() { mouse_.reset(); }

void SpaceMouseBridge::update(const teleop::SpaceMouseUpdate& u) {
  if (u.button && u.button->second) {
    if (u.button->first == 0) {
      gripper_ = gripper_ > 0.5 ? 0.0 : 1.0;
      gripper_pending_ = true;
    } else if (u.button->first == 1) {
      runtime::Teleop toggle;
      toggle.kind = runtime::Teleop::Kind::label_toggle;
      toggle.origin = "spacemouse";
      (void)control_.submit(toggle);  // the runtime logs what it did
    }
  }
  runtime::TeleopMotion motion;
  for (int i = 0; i < 6; ++i) motion.twist[static_cast<std::size_t>(i)] = u.input.twist[i];
  motion.deadman = u.input.deadman && !u.lost;
  if (gripper_pending_ && motion.deadman) motion.gripper = gripper_;
  const runtime::CommandResult result = control_.teleop_input(motion);
  if (u.lost) spdlog::error("SpaceMouse: {}; the arm is stopped and no more input is read", u.reason);
  if (result.ok) {
    gripper_pending_ = false;
    if (dropping_) spdlog::info("SpaceMouse: teleoperation is on; the arm follows the device");
    dropping_ = false;
  } else if (!dropping_ && !u.lost) {
    spdlog::info("SpaceMouse: readings dropped: {}", result.message);
    dropping_ = true;
  }
}

}  // namespace aura::host
