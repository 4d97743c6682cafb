# aura_plugin: loading plugin shared objects (Boost.DLL), ABI negotiation, the registry,
# live instances and host services.
add_library(aura_plugin STATIC
  errors.cpp
  host_services.cpp
  host_values.cpp
  instance.cpp
  isolated_proxy.cpp
  isolation_protocol.cpp
  library.cpp
  registry.cpp
  runner_process.cpp
  search_path.cpp
  task_plugins.cpp)
target_include_directories(aura_plugin PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_plugin
  PUBLIC aura_task aura_model aura_json Aura::sdk nlohmann_json::nlohmann_json
  PRIVATE Boost::headers spdlog::spdlog Threads::Threads ${CMAKE_DL_LIBS})
target_link_libraries(aura_core INTERFACE aura_plugin)
