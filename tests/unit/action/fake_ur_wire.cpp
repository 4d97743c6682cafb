// The fake UR controller's wire helpers (fake_ur_wire.hpp).
#include "fake_ur_wire.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace aura::test::fake_ur {

namespace rtde = action::rtde;

int listen_local(std::uint16_t& port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("fake UR: socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 8) != 0)
    throw std::runtime_error("fake UR: bind/listen");
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

void send_all(int fd, const std::string& s) {
  std::size_t at = 0;
  while (at < s.size()) {
    const ssize_t n = ::send(fd, s.data() + at, s.size() - at, MSG_NOSIGNAL);
    if (n > 0) {
      at += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, 200) != 1) return;
    } else {
      return;
    }
  }
}

std::optional<rtde::FieldType> output_type(const std::string& name) {
  if (name == "timestamp" || name == "speed_scaling") return rtde::FieldType::float64;
  if (name == "actual_q" || name == "actual_qd" || name == "actual_TCP_pose") return rtde::FieldType::vector6d;
  if (name == "runtime_state") return rtde::FieldType::uint32;
  if (name == "robot_mode" || name == "safety_mode") return rtde::FieldType::int32;
  return std::nullopt;
}

std::vector<double> list_after(const std::string& s, std::size_t from) {
  std::vector<double> v;
  std::size_t at = s.find('[', from);
  if (at == std::string::npos) return v;
  const std::size_t end = s.find(']', at);
  const char* p = s.c_str() + at + 1;
  while (p < s.c_str() + end) {
    char* next = nullptr;
    const double x = std::strtod(p, &next);
    if (next == p) break;
    v.push_back(x);
    p = next;
    while (*p == ',' || *p == ' ') ++p;
  }
  return v;
}

double keyword(const std::string& s, const std::string& key, double fallback) {
  const std::size_t at = s.find(key);
  return at == std::string::npos ? fallback : std::strtod(s.c_str() + at + key.size(), nullptr);
}

int input_register(const std::string& name) {
  const std::string prefix = "input_int_register_";
  if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) return -1;
  char* end = nullptr;
  const long n = std::strtol(name.c_str() + prefix.size(), &end, 10);
  return *end == '\0' && n >= 0 && n < kRegisters ? static_cast<int>(n) : -1;
}


std::optional<Watch> parse_watch(const std::string& script) {
  const std::string read = "read_input_integer_register(";
  Watch w;
  w.declared_at = script.find(read);
  if (w.declared_at == std::string::npos) return std::nullopt;
  w.reg = static_cast<int>(std::strtol(script.c_str() + w.declared_at + read.size(), nullptr, 10));
  const std::size_t step = script.find("get_steptime()", w.declared_at);
  const std::size_t compare = step == std::string::npos ? step : script.find("> ", step);
  const std::size_t halt = compare == std::string::npos ? compare : script.find("halt", compare);
  if (halt == std::string::npos || w.reg < 0 || w.reg >= kRegisters) return std::nullopt;
  w.timeout_s = std::strtod(script.c_str() + compare + 2, nullptr);
  w.ends_force_mode = script.substr(compare, halt - compare).find("end_force_mode()") != std::string::npos;
  const std::size_t def = script.find("def ");
  if (def != std::string::npos) w.program = script.substr(def + 4, script.find('(', def) - def - 4);
  return w;
}

}  // namespace aura::test::fake_ur
