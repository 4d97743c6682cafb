# aura_teleop: teleoperation input devices (TeleopInput); the SpaceMouse through libspnav
# (Debian libspnav-dev) and the spacenavd daemon's UNIX socket. It needs no other area.
find_path(AURA_SPNAV_INCLUDE_DIR spnav.h REQUIRED)
find_library(AURA_SPNAV_LIBRARY spnav REQUIRED)
add_library(aura_teleop STATIC spacemouse.cpp)
target_include_directories(aura_teleop PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_include_directories(aura_teleop SYSTEM PRIVATE ${AURA_SPNAV_INCLUDE_DIR})
target_link_libraries(aura_teleop PUBLIC Eigen3::Eigen Threads::Threads)
# libspnav.so 1.0 calls sqrt and sincos without naming libm itself.
target_link_libraries(aura_teleop PRIVATE ${AURA_SPNAV_LIBRARY} m spdlog::spdlog)
target_link_libraries(aura_core INTERFACE aura_teleop)
