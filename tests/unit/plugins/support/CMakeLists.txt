# plugins/support: the in-tree plugins' support library.
aura_add_test(test_plugin_support
  SOURCES test_frame.cpp test_json.cpp test_run.cpp
  LIBRARIES aura_plugin_support aura_opencv)
