// auraplug/support/json.hpp -- JSON in and errors out for the in-tree plugins.
//
// Every in-tree plugin parses its config, host->read_task and host->read_world through
// parse_or_throw, so a bad text is one sdk::Error(AURA_INVALID_ARGUMENT) that names the
// plugin, what was read, the 1-based line and column and what was wrong:
//   "gesture: config is not JSON: 1:9: invalid JSON: syntax error ..."
// The SDK turns the sdk::Error into the ABI status and message; nothing crosses the ABI.
#pragma once

#include <string>
#include <string_view>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::support {

// `text` parsed; throws sdk::Error(AURA_INVALID_ARGUMENT, "<who>: <what> is not JSON:
// <line>:<column>: ...").
nlohmann::json parse_or_throw(std::string_view text, std::string_view who, const std::string& what);

// The same, and the document must be an object ("<who>: <what>: found <kind>, expected a
// JSON object" otherwise).
nlohmann::json parse_object_or_throw(std::string_view text, std::string_view who, const std::string& what);

// The error's diagnostics one a line, each prefixed "<who>: ".
std::string prefixed(std::string_view who, const DiagnosticError& error);

}  // namespace aura::support
