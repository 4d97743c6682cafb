# The model-free, perception-grounded intent monitor (issue 24): step progress from where
# the person's hands are in the frame (colour segmentation), perception's object locations
# in the world model, dwell times and the DAG with expected durations as a prior.
# aura_observed_progress_core holds the hand segmentation and the inference so tests and the
# benchmark link them directly; the plugin wraps them behind the C ABI.
add_library(aura_observed_progress_core STATIC src/hands.cpp src/config.cpp src/progress.cpp)
target_include_directories(aura_observed_progress_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aura_observed_progress_core PUBLIC aura_plugin_support aura_opencv nlohmann_json::nlohmann_json)

aura_add_plugin(observed_progress SOURCES src/plugin.cpp LIBRARIES aura_observed_progress_core)
