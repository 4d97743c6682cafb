# aura_export: recorded episodes to other datasets' layouts (aura-eval export; docs/recording.md
# "Export"). Reads episodes with OpenCV (the MP4s) and the HDF5 C library (signals.h5); the
# Parquet files are written by the Node script tools/lerobot-parquet (Debian has no C++ Parquet).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(aura_export STATIC episode.cpp lerobot.cpp parquet_tool.cpp stats.cpp)
target_include_directories(aura_export PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_include_directories(aura_export SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(aura_export PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS}
  AURA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(aura_export PUBLIC nlohmann_json::nlohmann_json
  PRIVATE aura_opencv ${HDF5_C_LIBRARIES} spdlog::spdlog)
target_link_libraries(aura_core INTERFACE aura_export)
