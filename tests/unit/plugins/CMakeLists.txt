# Tests of plugins/: tests/unit/plugins/<kind>/<name> mirrors plugins/<kind>/<name>, and
# tests/unit/plugins/support mirrors the in-tree support libraries.
add_subdirectory(support)
add_subdirectory(engines/hybrid_bt)
foreach(monitor activity affordance gesture intent observed_progress perception performance replay sim_poses sound)
  add_subdirectory(monitors/${monitor})
endforeach()
