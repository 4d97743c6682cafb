#include "aura/teleop/spacemouse.hpp"

#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace aura::teleop {

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kSocketEnv = "SPNAV_SOCKET";
constexpr const char* kDefaultSocket = "/var/run/spnav.sock";  // spacenavd's, and libspnav's default
// The longest the reader sleeps in poll(), so that the destructor's stop is seen promptly.
constexpr auto kMaxWait = std::chrono::milliseconds(50);

// libspnav's one connection per process.
std::atomic<bool> g_open{false};

std::string resolve_socket(const std::string& configured) {
  if (!configured.empty()) return configured;
  const char* env = std::getenv(kSocketEnv);
  return env != nullptr && *env != '\0' ? env : kDefaultSocket;
}

// Connects to `path` and hangs up: "" when a daemon accepts there, else why not.
std::string probe(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path)
    return "the path is longer than " + std::to_string(sizeof addr.sun_path - 1) + " bytes";
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::strerror(errno);
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  const int error = errno;
  ::close(fd);
  return rc == 0 ? "" : std::strerror(error);
}

std::string unreachable(const std::string& path, const std::string& why) {
  return "SpaceMouse: cannot connect to spacenavd at " + path + ": " + why +
         "; is spacenavd running? (SPNAV_SOCKET overrides the path)";
}

// spnav_open with SPNAV_SOCKET set to `path` (libspnav tries it first), the variable
// restored afterwards.
int open_at(const std::string& path) {
  const char* before = std::getenv(kSocketEnv);
  const std::optional<std::string> saved = before != nullptr ? std::optional<std::string>(before) : std::nullopt;
  ::setenv(kSocketEnv, path.c_str(), 1);
  const int rc = spnav_open();
  if (saved)
    ::setenv(kSocketEnv, saved->c_str(), 1);
  else
    ::unsetenv(kSocketEnv);
  return rc;
}

// After poll() reported `revents` on libspnav's socket and its events were read: why the
// connection is over, or nothing when it is alive. libspnav reads an end of file as "no
// event", so it is looked for here, without taking any bytes.
std::optional<std::string> connection_problem(int fd, short revents) {
  if ((revents & POLLNVAL) != 0) return "the socket is not open";
  if ((revents & POLLERR) != 0) {
    int error = 0;
    socklen_t length = sizeof error;
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
    return std::string("socket error: ") + std::strerror(error);
  }
  char byte = 0;
  const ssize_t n = ::recv(fd, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
  if (n == 0) return "spacenavd closed the connection";
  if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)
    return std::string("read: ") + std::strerror(errno);
  return std::nullopt;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SpaceMouse: " + what);
}

}  // namespace

void validate(const SpaceMouseConfig& config) {
  require(std::isfinite(config.full_scale) && config.full_scale > 0.0,
          "full_scale must be > 0 (got " + std::to_string(config.full_scale) + ")");
  require(config.deadband >= 0.0 && config.deadband < 1.0,
          "deadband must be in [0, 1) (got " + std::to_string(config.deadband) + ")");
  require(std::isfinite(config.max_linear_velocity) && config.max_linear_velocity >= 0.0,
          "max_linear_velocity must be >= 0 (got " + std::to_string(config.max_linear_velocity) + ")");
  require(std::isfinite(config.max_angular_velocity) && config.max_angular_velocity >= 0.0,
          "max_angular_velocity must be >= 0 (got " + std::to_string(config.max_angular_velocity) + ")");
  require(config.rate_hz > 0.0 && config.rate_hz <= 1000.0,
          "rate_hz must be in (0, 1000] (got " + std::to_string(config.rate_hz) + ")");
  for (std::size_t i = 0; i < 6; ++i) {
    require(config.axis_map[i] >= 0 && config.axis_map[i] < 6, "axis_map[" + std::to_string(i) +
                                                                   "] must be a device axis 0..5 (got " +
                                                                   std::to_string(config.axis_map[i]) + ")");
    require(config.axis_sign[i] == 1 || config.axis_sign[i] == -1,
            "axis_sign[" + std::to_string(i) + "] must be 1 or -1 (got " + std::to_string(config.axis_sign[i]) + ")");
  }
}

Eigen::Matrix<double, 6, 1> twist_from_axes(const std::array<int, 6>& axes, const SpaceMouseConfig& config) {
  validate(config);
  Eigen::Matrix<double, 6, 1> twist;
  for (std::size_t i = 0; i < 6; ++i) {
    const int reading = axes[static_cast<std::size_t>(config.axis_map[i])];
    const double deflection = std::clamp(reading / config.full_scale, -1.0, 1.0);
    const double size = std::abs(deflection);
    const double scaled = size <= config.deadband ? 0.0 : (size - config.deadband) / (1.0 - config.deadband);
    const double max = i < 3 ? config.max_linear_velocity : config.max_angular_velocity;
    twist[static_cast<Eigen::Index>(i)] = config.axis_sign[i] * std::copysign(scaled, deflection) * max;
  }
  return twist;
}

SpaceMouse::SpaceMouse(SpaceMouseConfig config, Callback on_update)
    : config_(std::move(config)), on_update_(std::move(on_update)) {
  validate(config_);
  if (!on_update_) throw std::invalid_argument("SpaceMouse: the update callback is empty");
  if (g_open.exchange(true))
    throw std::runtime_error(
        "SpaceMouse: another SpaceMouse is open in this process (libspnav keeps one connection per process)");
  bool opened = false;
  try {
    socket_ = resolve_socket(config_.socket);
    // Our own connection first: libspnav reports no reason, and on failure it would go on
    // to /etc/spnavrc's socket and /var/run/spnav.sock.
    if (const std::string why = probe(socket_); !why.empty()) throw std::runtime_error(unreachable(socket_, why));
    if (open_at(socket_) == -1) throw std::runtime_error(unreachable(socket_, "libspnav's spnav_open failed"));
    opened = true;
    fd_ = spnav_fd();
    protocol_ = spnav_protocol();
    if (protocol_ >= 1) {
      // libspnav sends the name whatever the protocol; a v0 daemon would read it as
      // sensitivities, hence only here.
      if (spnav_client_name(config_.client_name.c_str()) == -1)
        spdlog::warn("SpaceMouse: could not send the client name to spacenavd at {}", socket_);
      if (spnav_evmask(SPNAV_EVMASK_MOTION | SPNAV_EVMASK_BUTTON | SPNAV_EVMASK_DEV) == -1)
        spdlog::warn("SpaceMouse: spacenavd at {} did not confirm the event mask", socket_);
      std::array<char, 256> name{};
      if (spnav_dev_name(name.data(), static_cast<int>(name.size())) > 0)
        device_ = std::string("spacemouse: ") + name.data();
    }
    spdlog::info("SpaceMouse: connected to spacenavd at {} (protocol {}, {})", socket_, protocol_, device_);
    connected_.store(true);
    reader_ = std::thread(&SpaceMouse::run, this);
  } catch (...) {
    if (opened) spnav_close();
    g_open.store(false);
    throw;
  }
}

SpaceMouse::~SpaceMouse() {
  stop_.store(true);
  if (reader_.joinable()) reader_.join();
  spnav_close();
  g_open.store(false);
}

void SpaceMouse::run() {
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config_.rate_hz));
  auto next = Clock::now() + period;
  while (!stop_.load()) {
    const auto now = Clock::now();
    if (now >= next) {
      emit(std::nullopt);
      next += period;
      if (next <= now) next = now + period;  // after a stall: no burst of catch-up updates
      continue;
    }
    const auto wait = std::min<Clock::duration>(next - now, kMaxWait);
    const int timeout_ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(wait).count());
    pollfd watched{fd_, POLLIN, 0};
    const int ready = ::poll(&watched, 1, timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      lose(std::string("poll: ") + std::strerror(errno));
      return;
    }
    if (ready == 0) continue;
    if (drain()) next = Clock::now() + period;
    if (const auto problem = connection_problem(fd_, watched.revents)) {
      lose(*problem);
      return;
    }
  }
}

// Takes every event libspnav has read or can read now; true when an update went out.
bool SpaceMouse::drain() {
  bool emitted = false;
  bool moved = false;
  spnav_event event{};
  while (spnav_poll_event(&event) != 0) {
    switch (event.type) {
      case SPNAV_EVENT_MOTION:
        axes_ = {event.motion.x, event.motion.y, event.motion.z, event.motion.rx, event.motion.ry, event.motion.rz};
        moved = true;
        break;
      case SPNAV_EVENT_BUTTON:
        emit(std::make_pair(event.button.bnum, event.button.press != 0));
        emitted = true;
        moved = false;  // that update carried the latest reading
        break;
      case SPNAV_EVENT_DEV:
        if (event.dev.op == SPNAV_DEV_RM) {
          spdlog::warn("SpaceMouse: spacenavd at {} lost its device (id {}); the reading is zero", socket_,
                       event.dev.id);
          axes_ = {};
          moved = true;
        } else {
          spdlog::info("SpaceMouse: spacenavd at {} added a device (id {}, USB {:04x}:{:04x})", socket_, event.dev.id,
                       event.dev.usbid[0], event.dev.usbid[1]);
        }
        break;
      default:
        break;
    }
  }
  if (moved) {
    emit(std::nullopt);
    emitted = true;
  }
  return emitted;
}

void SpaceMouse::emit(const std::optional<std::pair<int, bool>>& button) {
  SpaceMouseUpdate update;
  update.input.twist = twist_from_axes(axes_, config_);
  update.input.deadman = true;
  update.input.device = device_;
  update.axes = axes_;
  update.button = button;
  deliver(update);
}

void SpaceMouse::lose(const std::string& reason) {
  connected_.store(false);
  spdlog::warn("SpaceMouse: connection to spacenavd at {} lost: {}", socket_, reason);
  SpaceMouseUpdate update;
  update.input.device = device_;
  update.lost = true;
  update.reason = reason;
  deliver(update);
}

void SpaceMouse::deliver(const SpaceMouseUpdate& update) {
  try {
    on_update_(update);
  } catch (const std::exception& e) {
    spdlog::error("SpaceMouse: the update callback threw: {}", e.what());
  } catch (...) {
    spdlog::error("SpaceMouse: the update callback threw a non-standard exception");
  }
}

}  // namespace aura::teleop
