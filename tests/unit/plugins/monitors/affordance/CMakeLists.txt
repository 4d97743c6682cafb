if(TARGET aura_world)
  aura_add_test(test_monitors_affordance
    SOURCES test_affordance.cpp
    LIBRARIES aura_affordance_core aura_world)
endif()
