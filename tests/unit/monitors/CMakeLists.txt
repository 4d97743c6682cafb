# The monitors of issue #13: pose input, gesture and activity.
aura_add_test(test_monitors_gesture
  SOURCES test_pose_message.cpp test_gesture.cpp test_pose_http.cpp
  LIBRARIES aura_gesture_core aura_opencv Boost::headers Threads::Threads)
aura_add_test(test_monitors_activity
  SOURCES test_activity.cpp
  LIBRARIES aura_activity_core aura_opencv Boost::headers Threads::Threads)
if(TARGET aura_world)
  aura_add_test(test_monitors_affordance
    SOURCES test_affordance.cpp
    LIBRARIES aura_affordance_core aura_world)
endif()
aura_add_test(test_monitors_performance SOURCES test_performance.cpp LIBRARIES aura_performance_core)
