#include "aura/runtime/run_outputs.hpp"

#include <stdexcept>
#include <system_error>

namespace aura::runtime {

RunOutputs::RunOutputs(std::optional<std::filesystem::path> dir) : dir_(std::move(dir)) {
  if (!dir_) return;
  std::error_code ec;
  std::filesystem::create_directories(*dir_, ec);
  if (ec) throw std::runtime_error(dir_->string() + ": cannot create the output directory: " + ec.message());
  decisions_ = open("decisions.jsonl");
  evidence_ = open("evidence.jsonl");
  snapshots_ = open("snapshots.jsonl");
}

std::ofstream RunOutputs::open(const std::string& file) {
  std::ofstream out(*dir_ / file, std::ios::out | std::ios::trunc);
  if (!out) throw std::runtime_error((*dir_ / file).string() + ": cannot write");
  return out;
}

void RunOutputs::line(std::ofstream& out, const nlohmann::json& row) {
  if (!dir_) return;
  out << row.dump() << '\n';
}

void RunOutputs::write_json(const std::string& file, const nlohmann::json& value) {
  if (!dir_) return;
  const auto path = *dir_ / file;
  const auto temp = *dir_ / (file + ".tmp");
  {
    std::ofstream out(temp, std::ios::out | std::ios::trunc);
    if (!out) throw std::runtime_error(temp.string() + ": cannot write");
    out << value.dump(2) << '\n';
  }
  std::filesystem::rename(temp, path);
}

void RunOutputs::flush() {
  if (!dir_) return;
  decisions_.flush();
  evidence_.flush();
  snapshots_.flush();
}

}  // namespace aura::runtime
