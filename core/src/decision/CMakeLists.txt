# aura_decision: the typed decision the core acts on and logs (engine answer -> Decision -> row).
add_library(aura_decision STATIC decision.cpp)
target_include_directories(aura_decision PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_decision PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(aura_core INTERFACE aura_decision)
