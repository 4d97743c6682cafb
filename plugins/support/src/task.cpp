#include "auraplug/support/task.hpp"

#include "aura/task/loader.hpp"
#include "auraplug/support/json.hpp"

namespace aura::support {

task::Task load_task(const sdk::Host& host, std::string_view who) {
  try {
    return task::load_task_from_read_task(host.read_task());
  } catch (const DiagnosticError& e) {
    throw sdk::Error(AURA_INVALID_ARGUMENT, prefixed(who, e));
  }
}

}  // namespace aura::support
