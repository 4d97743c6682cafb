# Thin mains over the core library.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/aura-host.cpp)
  add_executable(aura-host aura-host.cpp)
  target_link_libraries(aura-host PRIVATE aura_host aura_api aura_action aura_twin aura_task
    CLI11::CLI11 spdlog::spdlog)
  add_dependencies(aura-host aura_plugins)
  install(TARGETS aura-host RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/aura-eval.cpp)
  add_executable(aura-eval aura-eval.cpp)
  # aura_host: `aura-eval study` runs its conditions through the host's run_task.
  target_link_libraries(aura-eval PRIVATE aura_eval aura_export aura_host aura_twin aura_task CLI11::CLI11 spdlog::spdlog)
  add_dependencies(aura-eval aura_plugins)
  install(TARGETS aura-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
# The process that hosts one isolated plugin instance (aura/plugin/isolation.hpp).
add_executable(aura-plugin-runner aura-plugin-runner.cpp)
target_link_libraries(aura-plugin-runner PRIVATE aura_plugin spdlog::spdlog)
install(TARGETS aura-plugin-runner RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The site dashboard: every cell on a broker, read-only (docs/distributed.md, "Site dashboard").
add_executable(aura-site aura-site.cpp)
target_link_libraries(aura-site PRIVATE aura_site CLI11::CLI11 spdlog::spdlog)
install(TARGETS aura-site RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
