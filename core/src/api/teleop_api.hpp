// teleop_api.hpp (internal to aura_api) -- the teleoperation endpoints (docs/api.md,
// "Teleoperation"):
//   POST /api/teleop/start {"cancel_running": false}   Teleop start (queued to the cycle)
//   POST /api/teleop/end {}                            Teleop end (queued)
//   POST /api/teleop/label {"skill": ID} | {"end": true}   a labeled intervention (queued)
//   POST /api/teleop/input {"twist": [6 numbers], "deadman": bool, "gripper": c}
//        straight to the executor from the server's thread (RuntimeControl::teleop_input)
//   GET  /api/teleop   the mode: the world's extensions.teleop and the arm's teleop state
// The bodies are checked here (a 400 names the field); the rest is the runtime's.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "aura/runtime/runtime_control.hpp"

namespace aura::api {

// Whether `path` is one of the POST endpoints above.
bool is_teleop_post(std::string_view path);

// The command a queued endpoint carries, or the reply (a 400, or the input's answer).
std::variant<runtime::Command, Reply> teleop_post(std::string_view path, const nlohmann::json& body,
                                                  runtime::RuntimeControl& control, const std::string& origin);

// GET /api/teleop from the snapshot's JSON.
nlohmann::json teleop_state_json(const nlohmann::json& snapshot);

}  // namespace aura::api
