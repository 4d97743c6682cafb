// Internal to aura_export: runs the Node Parquet writer (tools/lerobot-parquet/write_parquet.mjs)
// on a table spec. Throws std::runtime_error with the writer's own message when node is not
// on PATH, the script is missing, its npm packages are not installed, or it fails.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace aura::exporter {

std::filesystem::path default_parquet_writer();  // $AURA_PARQUET_WRITER, else the source tree's script
void write_parquet_tables(const nlohmann::json& spec, const std::filesystem::path& work_dir,
                          const std::filesystem::path& script, const std::string& node);

}  // namespace aura::exporter
