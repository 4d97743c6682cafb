# aura_site: aura-site, the read-only site dashboard over the cells' MQTT topics
# (docs/distributed.md, "Site dashboard"); its page is embedded like the cell dashboard.
file(GLOB page_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
list(SORT page_files)
list(JOIN page_files "|" page_files_arg)  # one shell word
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/site_assets.cpp)
set(embed_script ${PROJECT_SOURCE_DIR}/core/src/api/embed_assets.cmake)
add_custom_command(
  OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${assets_cpp} "-DFILES=${page_files_arg}" -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/page
          -DNAMESPACE=aura::site -DHEADER=aura/site/assets.hpp -P ${embed_script}
  DEPENDS ${page_files} ${embed_script}
  COMMENT "Embedding the site dashboard's files"
  VERBATIM)

add_library(aura_site STATIC cell_book.cpp site.cpp ${assets_cpp})
target_include_directories(aura_site PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_site PUBLIC aura_api aura_mqtt nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
target_link_libraries(aura_core INTERFACE aura_site)
