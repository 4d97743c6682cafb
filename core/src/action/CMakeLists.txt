# aura_action: the .prog language, named positions, UR5 kinematics, robot backends and the
# program interpreter (paper §3.6, §4.1.1).
add_library(aura_action STATIC
  arm_model.cpp
  check.cpp
  collision.cpp
  collision_scene.cpp
  live_scene.cpp
  interpreter.cpp
  kinematics.cpp
  motion_check.cpp
  motion_guard.cpp
  motion_plan.cpp
  motion_bounds.cpp
  named_positions.cpp
  program.cpp
  program_args.cpp
  program_statements.cpp
  robotiq.cpp
  rtde.cpp
  separation.cpp
  sim_robot.cpp
  task_motion_check.cpp
  teleop_control.cpp
  ur_backend.cpp
  ur_io.cpp
  urscript.cpp)
target_include_directories(aura_action PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_action PUBLIC aura_json Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(aura_action PRIVATE fcl)
target_link_libraries(aura_core INTERFACE aura_action)

# OMPL for joint-space planning (motion_plan.cpp only; its headers stay out of ours). Only
# OMPL's own include folder, as a system one (OMPL_INCLUDE_DIRS also lists /usr/include),
# and only libompl itself: it carries its Boost dependencies, whose -dev links OMPL_LIBRARIES
# names but libompl-dev does not install.
find_package(ompl 1.5 REQUIRED)
find_library(AURA_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH REQUIRED)
target_include_directories(aura_action SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
target_link_libraries(aura_action PRIVATE ${AURA_OMPL_LIBRARY} spdlog::spdlog)
