# aura_api: the REST API, its live event stream and the dashboard (Boost.Beast).
file(GLOB dashboard_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/*)
list(SORT dashboard_files)
list(JOIN dashboard_files "|" dashboard_files_arg)  # one shell word
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/dashboard_assets.cpp)
add_custom_command(
  OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${assets_cpp} "-DFILES=${dashboard_files_arg}"
          -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/dashboard -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${dashboard_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the dashboard's files"
  VERBATIM)

add_library(aura_api STATIC
  api.cpp
  auth.cpp
  robot_api.cpp
  speech_api.cpp
  teleop_api.cpp
  host_http.cpp
  server.cpp
  ${assets_cpp})
target_include_directories(aura_api PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_api PUBLIC aura_runtime aura_source aura_eval aura_task aura_world aura_opencv
  nlohmann_json::nlohmann_json spdlog::spdlog Boost::headers Threads::Threads)
target_link_libraries(aura_core INTERFACE aura_api)
