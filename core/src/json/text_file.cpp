#include "aura/json/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace aura::json {

namespace {

// What a non-regular file is, for "X, expected a regular file".
const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Closes the descriptor on every path out.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

void failure(const std::filesystem::path& path, std::vector<Diagnostic>& out, std::string message) {
  out.push_back({path.string(), "", 0, 0, std::move(message)});
}

}  // namespace

std::optional<std::string> read_text_file(const std::filesystem::path& path, std::vector<Diagnostic>& out,
                                          std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO with no writer must not wait for one.
  const Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (file.fd < 0) {
    const int error = errno;
    failure(path, out, error == ENOENT ? std::string("no such file, expected a regular file")
                                       : std::string("cannot open: ") + std::strerror(error));
    return std::nullopt;
  }
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) {
    failure(path, out, std::string("cannot stat: ") + std::strerror(errno));
    return std::nullopt;
  }
  if (!S_ISREG(info.st_mode)) {
    failure(path, out, std::string(kind_of(info.st_mode)) + ", expected a regular file");
    return std::nullopt;
  }
  const std::string limit = "the limit of " + std::to_string(max_bytes) + " bytes";
  if (static_cast<std::size_t>(info.st_size) > max_bytes) {
    failure(path, out, std::to_string(info.st_size) + " bytes, more than " + limit);
    return std::nullopt;
  }
  std::string text;
  text.resize(static_cast<std::size_t>(info.st_size));
  std::size_t have = 0;
  for (;;) {
    if (have == text.size()) text.resize(std::min(text.size() + 4096, max_bytes + 1));  // the file may grow
    if (have == text.size()) break;
    const ssize_t n = ::read(file.fd, text.data() + have, text.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      failure(path, out, std::string("cannot read: ") + std::strerror(errno));
      return std::nullopt;
    }
    if (n == 0) break;
    have += static_cast<std::size_t>(n);
  }
  if (have > max_bytes) {
    failure(path, out, "grew past " + limit + " while being read");
    return std::nullopt;
  }
  text.resize(have);
  return text;
}

std::string read_text_file_or_throw(const std::filesystem::path& path, std::size_t max_bytes) {
  std::vector<Diagnostic> out;
  if (auto text = read_text_file(path, out, max_bytes)) return std::move(*text);
  throw DiagnosticError(std::move(out));
}

}  // namespace aura::json
