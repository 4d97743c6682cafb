// auraplug/support/task.hpp -- the typed task for a plugin that needs skills and
// expressions rather than read_task's JSON.
#pragma once

#include <string_view>

#include <aura/plugin.hpp>

#include "aura/task/task.hpp"

namespace aura::support {

// The task as the host loaded it (its folder and the same --set overrides, from
// host->read_task). Throws sdk::Error(AURA_INVALID_ARGUMENT) with the loader's
// diagnostics, each prefixed "<who>: ".
task::Task load_task(const sdk::Host& host, std::string_view who);

}  // namespace aura::support
