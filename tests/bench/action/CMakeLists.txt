aura_add_bench(bench_action
  SOURCES bench_action.cpp bench_separation.cpp
  LIBRARIES aura_action)
aura_add_bench(bench_motion_check
  SOURCES bench_motion_check.cpp
  LIBRARIES aura_action)

# One OMPL plan round the pillar of the planning test scene (target: median < 100 ms).
aura_add_bench(bench_motion_plan
  SOURCES bench_motion_plan.cpp
  LIBRARIES aura_action)
if(TARGET bench_motion_plan)
  target_include_directories(bench_motion_plan PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/action)
endif()

# Teleoperation: the controller's period, and one input through the prog executor's C ABI.
aura_add_bench(bench_teleop SOURCES bench_teleop.cpp LIBRARIES aura_action aura_plugin)
if(TARGET bench_teleop)
  add_dependencies(bench_teleop aura_plugin_prog)
endif()
