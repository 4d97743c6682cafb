# The perception monitor (paper §3.3.2): aura_perception_core holds the logic (backends,
# spatial reasoning, evidence, overlays) so tests and benchmarks link it directly; the
# plugin wraps it behind the C ABI.
add_library(aura_perception_core STATIC
  src/types.cpp
  src/config.cpp
  src/wire.cpp
  src/color_segmenter.cpp
  src/aruco_segmenter.cpp
  src/http_segmenter.cpp
  src/segmenter.cpp
  src/tracker.cpp
  src/evidence.cpp
  src/overlay.cpp)
target_include_directories(aura_perception_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_perception_core PUBLIC aura_plugin_support aura_json aura_opencv nlohmann_json::nlohmann_json
  PRIVATE aura_model)

aura_add_plugin(perception SOURCES src/plugin.cpp LIBRARIES aura_perception_core)
