aura_add_test(test_perception
  SOURCES test_tracker.cpp test_wire.cpp test_http.cpp test_aruco.cpp test_config.cpp test_evidence.cpp
  LIBRARIES aura_perception_core Boost::headers Threads::Threads)
