# aura_source: where frames and timed events come from (FrameSource), the media kinds
# (video, camera, image folder, pattern, episode) and the registry other kinds (the twin)
# register a --source scheme in. It sits below every area that opens or implements a source.
add_library(aura_source STATIC media.cpp registry.cpp)
target_include_directories(aura_source PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_source PUBLIC aura_opencv nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(aura_core INTERFACE aura_source)
