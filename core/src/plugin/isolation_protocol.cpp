// The host <-> aura-plugin-runner wire (see aura/plugin/isolation_protocol.hpp).
#include "aura/plugin/isolation_protocol.hpp"

#include <cerrno>
#include <algorithm>
#include <cstring>

#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

namespace aura::plugin::wire {
namespace {

bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

ReadResult read_all(int fd, char* data, std::size_t size,
                    const std::optional<std::chrono::steady_clock::time_point>& deadline) {
  while (size > 0) {
    if (deadline) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(*deadline -
                                                                               std::chrono::steady_clock::now());
      pollfd p{fd, POLLIN, 0};
      const int ms = left.count() <= 0 ? 0 : static_cast<int>(std::min<long long>(left.count() + 1, 1 << 30));
      const int r = ::poll(&p, 1, ms);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) return ReadResult::error;
      if (r == 0) return ReadResult::timeout;
    }
    const ssize_t n = ::recv(fd, data, size, 0);
    if (n == 0) return ReadResult::closed;
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno == ECONNRESET ? ReadResult::closed : ReadResult::error;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return ReadResult::ok;
}

}  // namespace

bool send(int fd, Op op, std::int64_t a, std::int64_t b, const std::string& body) {
  Header h;
  h.op = static_cast<std::uint32_t>(op);
  h.size = static_cast<std::uint32_t>(body.size());
  h.a = a;
  h.b = b;
  if (body.size() > kMaxBody) return false;
  if (body.empty()) return write_all(fd, reinterpret_cast<const char*>(&h), sizeof h);
  // One buffer, one send in the common case: header and body together.
  std::string buffer(sizeof h + body.size(), '\0');
  std::memcpy(buffer.data(), &h, sizeof h);
  std::memcpy(buffer.data() + sizeof h, body.data(), body.size());
  return write_all(fd, buffer.data(), buffer.size());
}

ReadResult receive(int fd, Message& out, std::optional<std::chrono::steady_clock::time_point> deadline) {
  Header h;
  if (const ReadResult r = read_all(fd, reinterpret_cast<char*>(&h), sizeof h, deadline); r != ReadResult::ok)
    return r;
  if (h.size > kMaxBody) return ReadResult::error;
  out.op = static_cast<Op>(h.op);
  out.a = h.a;
  out.b = h.b;
  out.body.resize(h.size);
  if (h.size == 0) return ReadResult::ok;
  return read_all(fd, out.body.data(), h.size, deadline);
}

}  // namespace aura::plugin::wire
