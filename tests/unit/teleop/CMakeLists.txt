# The SpaceMouse through the real libspnav against a fake spacenavd on a UNIX socket
# (tests/support/fake_spacenavd.hpp).
aura_add_test(test_spacemouse SOURCES test_spacemouse.cpp LIBRARIES aura_teleop)
