// auraplug/hybrid_bt/snapshot_view.hpp -- the engine reads the world snapshot through the
// in-tree plugins' SnapshotView (auraplug/support/snapshot_view.hpp), the one the
// affordance monitor reads it with, so both see one world.
#pragma once

#include "auraplug/support/snapshot_view.hpp"

namespace aura::hybrid_bt {

using support::SkillRun;
using support::SnapshotView;

}  // namespace aura::hybrid_bt
