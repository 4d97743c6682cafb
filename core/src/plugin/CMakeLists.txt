# aura_plugin: loading plugin shared objects (Boost.DLL), ABI negotiation, the registry,
# live instances, host services, and the aura-host commands that only need plugins.
add_library(aura_plugin STATIC
  errors.cpp
  host_commands.cpp
  host_services.cpp
  host_values.cpp
  instance.cpp
  library.cpp
  registry.cpp
  search_path.cpp
  task_plugins.cpp
  workflow_config.cpp)
target_include_directories(aura_plugin PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_plugin
  PUBLIC aura_json Aura::sdk nlohmann_json::nlohmann_json
  PRIVATE Boost::headers spdlog::spdlog Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(aura_plugin PRIVATE AURA_VERSION="${PROJECT_VERSION}")
target_link_libraries(aura_core INTERFACE aura_plugin)
