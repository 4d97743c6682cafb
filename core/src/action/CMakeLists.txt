# aura_action: the .prog language, named positions, UR5 kinematics, robot backends and the
# program interpreter (paper §3.6, §4.1.1).
add_library(aura_action STATIC
  arm_model.cpp
  check.cpp
  interpreter.cpp
  kinematics.cpp
  motion_bounds.cpp
  named_positions.cpp
  program.cpp
  program_args.cpp
  program_statements.cpp
  robotiq.cpp
  rtde.cpp
  sim_robot.cpp
  ur_backend.cpp
  ur_io.cpp
  urscript.cpp)
target_include_directories(aura_action PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_action PUBLIC aura_json Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(aura_core INTERFACE aura_action)
