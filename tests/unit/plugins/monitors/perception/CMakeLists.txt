aura_add_test(test_perception
  SOURCES test_tracker.cpp test_wire.cpp test_http.cpp test_aruco.cpp test_config.cpp test_evidence.cpp
          test_plugin.cpp
  LIBRARIES aura_perception_core Aura::sdk Boost::headers Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_perception)
  add_dependencies(test_perception aura_plugin_perception)  # test_plugin.cpp dlopens it
endif()

# The same patches through the world model's parser (built only when the world area is).
if(TARGET aura_world)
  aura_add_test(test_perception_world
    SOURCES test_world_alignment.cpp
    LIBRARIES aura_perception_core aura_world)
endif()
