// The prog executor's maintenance requests on the UR controller (aura_skill_executor_api
// maintain, ABI 1.3): the answers of "robot_state" and "clear_protective_stop".
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <aura/plugin.hpp>

#include "aura/action/ur_backend.hpp"
#include "separation_guard.hpp"

namespace prog {

// {"safety_mode", "robot_mode", "message"} of the controller's newest state.
nlohmann::json ur_robot_state(const aura::action::UrBackend& ur, bool available);

// Clears a protective stop (UrBackend::clear_protective_stop): {"cleared", "done",
// "safety_mode", "robot_mode", "message"}. Throws aura::sdk::Error: AURA_BUSY when the
// controller refuses for now (its 5 s wait), AURA_ERROR when it cannot be done from here,
// with what was done so far in the reason.
nlohmann::json ur_clear_protective_stop(aura::action::UrBackend& ur);

// The answer of "clear_protective_stop" or "robot_state": {"action", "backend", "cleared",
// "done", "interrupted_run", "safety_mode", "robot_mode", "message"}. A latched separation
// stop (guard, may be null) is cleared first; then the UR controller's stop (ur null: the
// twin, nothing to clear). `running` names the run that keeps the robot from being stopped
// ("" when none): clearing is refused (AURA_BUSY) while one runs. Throws aura::sdk::Error.
nlohmann::json maintain_robot(const std::string& action, aura::action::UrBackend* ur, bool available,
                              SeparationGuard* guard, std::uint64_t interrupted_run, const std::string& running,
                              const aura::sdk::Host& host);

}  // namespace prog
