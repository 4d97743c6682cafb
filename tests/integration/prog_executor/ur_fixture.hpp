// The prog executor's "backend" config for the local fake UR controller
// (tests/unit/action/fake_ur_controller.hpp): its loopback ports, RTDE at 500 Hz and a
// quick reconnect, with `extra` keys merged over them (e.g. {"heartbeat_timeout_s", 1.0}).
#pragma once

#include <nlohmann/json.hpp>

#include "fake_ur_controller.hpp"

namespace prog_test {

inline nlohmann::json ur_backend(const aura::test::FakeUrController& fake, const nlohmann::json& extra = nlohmann::json::object()) {
  const auto c = fake.backend_config();
  nlohmann::json ur = {{"host", c.host},
                       {"rtde_port", c.rtde_port},
                       {"secondary_port", c.secondary_port},
                       {"dashboard_port", c.dashboard_port},
                       {"gripper_port", c.gripper_port},
                       {"rtde_frequency", 500},
                       {"reconnect_interval_s", 0.05}};
  ur.update(extra);
  return {{"ur", ur}};
}

}  // namespace prog_test
