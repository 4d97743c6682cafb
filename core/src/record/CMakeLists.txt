# aura_record: the episode recorder (aura-host ... --record DIR, docs/recording.md): camera
# streams to Matroska while recording and MP4 once closed (libavcodec and libavformat),
# robot signals to HDF5 (the C library), events and
# annotations to JSON, beside a run through the runtime's CycleTap.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(AURA_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
add_library(aura_record STATIC mkv_writer.cpp recorder.cpp recorder_tap.cpp remux.cpp signal_file.cpp video_track.cpp)
target_include_directories(aura_record PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_include_directories(aura_record SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(aura_record PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(aura_record
  PUBLIC aura_runtime aura_source aura_opencv nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE aura_action ${HDF5_C_LIBRARIES} PkgConfig::AURA_LIBAV spdlog::spdlog)
target_link_libraries(aura_core INTERFACE aura_record)
