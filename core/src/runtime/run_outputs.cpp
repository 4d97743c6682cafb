#include "aura/runtime/run_outputs.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include <spdlog/spdlog.h>

namespace aura::runtime {

namespace {

int open_for_write(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(errno));
  return fd;
}

}  // namespace

RunOutputs::RunOutputs(std::optional<std::filesystem::path> dir, std::chrono::milliseconds sync_period)
    : dir_(std::move(dir)), sync_period_(sync_period), last_sync_(std::chrono::steady_clock::now()) {
  if (!dir_) return;
  std::error_code ec;
  std::filesystem::create_directories(*dir_, ec);
  if (ec) throw std::runtime_error(dir_->string() + ": cannot create the output directory: " + ec.message());
  decisions_ = open("decisions.jsonl");
  evidence_ = open("evidence.jsonl");
  snapshots_ = open("snapshots.jsonl");
}

RunOutputs::~RunOutputs() {
  for (File* file : {&decisions_, &evidence_, &snapshots_})
    if (file->fd >= 0) ::close(file->fd);
}

RunOutputs::File RunOutputs::open(const std::string& name) {
  File file;
  file.path = *dir_ / name;
  file.fd = open_for_write(file.path);
  return file;
}

void RunOutputs::write_all(File& file, const std::string& data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(file.fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (!file.failed) spdlog::error("{}: cannot write: {}; later lines are lost", file.path.string(), std::strerror(errno));
      file.failed = true;
      return;
    }
    done += static_cast<std::size_t>(n);
    file.bytes += static_cast<std::uint64_t>(n);
  }
}

void RunOutputs::line(File& file, const nlohmann::json& row) {
  if (!dir_ || file.failed) return;
  std::string text = row.dump();
  text += '\n';
  write_all(file, text);
  sync_if_due();
}

void RunOutputs::evidence(const nlohmann::json& row) {
  if (tap_) tap_->row("evidence.jsonl", row);
  if (!dir_ || evidence_.failed) return;
  std::string text = row.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  text += '\n';
  if (evidence_.bytes + text.size() > evidence_max_bytes_) {
    const std::string source = row.contains("source") && row["source"].is_string() ? row["source"].get<std::string>() : "";
    if (not_logged_[source]++ == 0) {
      spdlog::warn("{} reached its cap of {} bytes (workflow_config outputs.evidence_max_mb): evidence of '{}' is "
                   "no longer logged, only counted in summary.json (it still reaches the world model)",
                   evidence_.path.string(), evidence_max_bytes_, source);
    }
    return;
  }
  write_all(evidence_, text);
  sync_if_due();
}

void RunOutputs::sync_if_due() {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_sync_ < sync_period_) return;
  flush();
}

void RunOutputs::write_json(const std::string& file, const nlohmann::json& value) {
  if (!dir_) return;
  const auto path = *dir_ / file;
  File temp{*dir_ / (file + ".tmp"), open_for_write(*dir_ / (file + ".tmp")), false};
  write_all(temp, value.dump(2) + '\n');
  ::fdatasync(temp.fd);
  ::close(temp.fd);
  if (temp.failed) throw std::runtime_error(temp.path.string() + ": cannot write");
  std::filesystem::rename(temp.path, path);
}

void RunOutputs::flush() {
  if (!dir_) return;
  for (File* file : {&decisions_, &evidence_, &snapshots_})
    if (file->fd >= 0) ::fdatasync(file->fd);
  last_sync_ = std::chrono::steady_clock::now();
}

}  // namespace aura::runtime
