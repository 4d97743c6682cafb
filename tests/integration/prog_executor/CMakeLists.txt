# The prog skill executor loaded as a shared object through the real C ABI.
aura_add_test(test_prog_executor
  SOURCES test_prog_executor.cpp
  LIBRARIES Aura::sdk nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
if(TARGET test_prog_executor)
  add_dependencies(test_prog_executor aura_plugin_prog)
endif()
