# aura_pose_core (plugins/support/src/pose): the pose message and the HTTP pose client.
aura_add_test(test_pose
  SOURCES test_pose_message.cpp test_pose_http.cpp
  LIBRARIES aura_pose_core aura_opencv Boost::headers Threads::Threads)
