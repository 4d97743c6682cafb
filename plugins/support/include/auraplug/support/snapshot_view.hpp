// auraplug/support/snapshot_view.hpp -- the in-tree plugins' name for the core's view of a
// world snapshot (aura/task/snapshot_view.hpp), which the runtime's manual-trigger gates
// read too.
#pragma once

#include "aura/task/snapshot_view.hpp"

namespace aura::support {

using task::SkillRun;
using task::SnapshotView;

}  // namespace aura::support
