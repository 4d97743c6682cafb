#include "auraplug/support/output_log.hpp"

#include <system_error>
#include <utility>

#include <aura/plugin.hpp>

namespace aura::support {

OutputLog::OutputLog(std::optional<std::filesystem::path> path, std::string who)
    : path_(std::move(path)), who_(std::move(who)) {}

void OutputLog::open() {
  if (!path_ || out_.is_open()) return;
  std::error_code ignored;  // a folder that cannot be made shows as the file's failure below
  std::filesystem::create_directories(path_->parent_path(), ignored);
  out_.open(*path_, std::ios::trunc);
  if (!out_) throw sdk::Error(AURA_ERROR, who_ + ": cannot write " + path_->string());
}

void OutputLog::close() {
  if (out_.is_open()) out_.close();
}

void OutputLog::write(const nlohmann::json& record) {
  if (!out_.is_open()) return;
  out_ << record.dump() << '\n';
  out_.flush();
}

}  // namespace aura::support
