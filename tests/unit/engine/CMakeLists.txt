aura_add_test(test_engine
  SOURCES test_branches.cpp test_determinism.cpp test_model.cpp test_plugin.cpp test_tree.cpp
  LIBRARIES aura_hybrid_bt_core aura_world aura_plugin)
if(TARGET test_engine)
  add_dependencies(test_engine aura_plugin_hybrid_bt)
endif()
