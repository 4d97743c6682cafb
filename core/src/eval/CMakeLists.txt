# aura_eval: offline evaluation (paper §3.1.3, §5): tracks, A-Score, baseline and intent
# metrics, the adversary suite, timeline figures and batch reports.
add_library(aura_eval STATIC
  adversaries.cpp
  alternatives.cpp
  ascore.cpp
  baselines.cpp
  decisions.cpp
  dtn_adversaries.cpp
  intent.cpp
  json_fields.cpp
  spans.cpp
  study.cpp
  study_report.cpp
  plot.cpp
  report.cpp
  track.cpp)
target_include_directories(aura_eval PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_eval PUBLIC aura_json aura_decision nlohmann_json::nlohmann_json spdlog::spdlog PRIVATE aura_opencv)
target_link_libraries(aura_core INTERFACE aura_eval)
