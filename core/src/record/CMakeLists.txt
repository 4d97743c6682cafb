# aura_record: the episode recorder (aura-host ... --record DIR, docs/recording.md): camera
# streams to MP4 (OpenCV's FFmpeg writer), robot signals to HDF5 (the C library), events and
# annotations to JSON, beside a run through the runtime's CycleTap.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(aura_record STATIC recorder.cpp recorder_tap.cpp signal_file.cpp video_track.cpp)
target_include_directories(aura_record PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_include_directories(aura_record SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(aura_record PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(aura_record
  PUBLIC aura_runtime aura_source aura_opencv nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE aura_action ${HDF5_C_LIBRARIES} spdlog::spdlog)
target_link_libraries(aura_core INTERFACE aura_record)
