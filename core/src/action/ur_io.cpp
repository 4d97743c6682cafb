// The UR backend's I/O thread (ur_io.hpp): sockets, handshakes, the heartbeat, and the
// parsing of what the controller sends.
#include "ur_io.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "aura/action/robotiq.hpp"
#include "aura/action/rtde.hpp"

namespace aura::action {

namespace {

using Clock = std::chrono::steady_clock;  // UrBackend::Io::Clock

const std::vector<std::string>& recipe_names() {
  static const std::vector<std::string> names = {"timestamp",    "actual_q",   "actual_qd",   "actual_TCP_pose",
                                                 "runtime_state", "robot_mode", "safety_mode", "speed_scaling"};
  return names;
}

const std::vector<std::string>& recipe_types() {
  static const std::vector<std::string> types = {"DOUBLE", "VECTOR6D", "VECTOR6D", "VECTOR6D",
                                                 "UINT32", "INT32",    "INT32",    "DOUBLE"};
  return types;
}

std::string heartbeat_input(const UrConfig& c) { return "input_int_register_" + std::to_string(c.heartbeat_register); }

std::string errno_text() { return std::strerror(errno); }

// A TCP connection with a timeout on connect; non-blocking afterwards.
int connect_tcp(const std::string& host, std::uint16_t port, double timeout_s, std::string& error) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found); rc != 0) {
    error = host + ":" + std::to_string(port) + ": " + ::gai_strerror(rc);
    return -1;
  }
  int fd = -1;
  for (addrinfo* a = found; a && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      rc = ::poll(&p, 1, static_cast<int>(timeout_s * 1000)) == 1 ? 0 : -1;
      int so = 0;
      socklen_t len = sizeof so;
      if (rc == 0 && (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so, &len) != 0 || so != 0)) {
        errno = so;
        rc = -1;
      } else if (rc != 0) {
        errno = ETIMEDOUT;
      }
    }
    if (rc != 0) {
      error = host + ":" + std::to_string(port) + ": " + errno_text();
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  if (fd >= 0) {
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  return fd;
}

bool send_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
    if (n > 0) {
      data.remove_prefix(static_cast<std::size_t>(n));
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, 1000) != 1) return false;
    } else {
      return false;
    }
  }
  return true;
}

// Reads what is there. false on EOF or an error.
bool read_some(int fd, std::string& into) {
  char buffer[8192];
  while (true) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n > 0) {
      into.append(buffer, static_cast<std::size_t>(n));
      if (static_cast<std::size_t>(n) < sizeof buffer) return true;
    } else if (n == 0) {
      return false;
    } else {
      return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    }
  }
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

UrBackend::Io::Io(const UrConfig& c) : cfg(c) {
  if (::pipe2(wake, O_NONBLOCK | O_CLOEXEC) != 0) throw std::runtime_error("ur: pipe2: " + errno_text());
  for (const auto& t : recipe_types()) types.push_back(*rtde::parse_field_type(t));
  thread = std::thread([this] { run(); });
}

UrBackend::Io::~Io() {
  {
    std::lock_guard lock(m);
    quit = true;
  }
  cv.notify_all();
  const char x = 0;
  (void)!::write(wake[1], &x, 1);
  thread.join();
  close_all("shut down", false);
  ::close(wake[0]);
  ::close(wake[1]);
}

bool UrBackend::Io::send_script(const std::string& script) { return secondary >= 0 && send_all(secondary, script); }

bool UrBackend::Io::send_line(Line& line, const std::string& text, Reply reply) {
  if (line.fd < 0) return false;
  line.waiters.push_back(std::move(reply));
  if (!send_all(line.fd, text)) {
    line.waiters.pop_back();
    return false;
  }
  return true;
}

std::optional<std::string> UrBackend::Io::request(Line& line, const std::string& command, std::unique_lock<std::mutex>& lock) {
  auto result = std::make_shared<std::optional<std::optional<std::string>>>();
  if (!send_line(line, command + "\n", [this, result](const std::optional<std::string>& r) {
        *result = r;
        cv.notify_all();
      }))
    return std::nullopt;
  cv.wait_for(lock, std::chrono::duration<double>(cfg.reply_timeout_s), [&] { return result->has_value(); });
  if (!result->has_value()) return std::nullopt;
  return **result;
}

void UrBackend::Io::run() {
  while (true) {
    {
      std::lock_guard lock(m);
      if (quit) return;
    }
    std::string error;
    if (connect_all(error)) {
      {
        std::lock_guard lock(m);
        connected = true;
        lost_reason.clear();
      }
      error = serve();
      close_all(error, true);
    } else {
      close_all(error, false);
    }
    std::unique_lock lock(m);
    cv.wait_for(lock, std::chrono::duration<double>(cfg.reconnect_interval_s), [this] { return quit; });
  }
}

void UrBackend::Io::close_all(const std::string& error, bool was_connected) {
  std::deque<Reply> orphans;
  {
    std::lock_guard lock(m);
    connected = false;
    lost_reason = error;
    if (was_connected && !quit) events.push_back({"connection_lost", "connection to the controller lost: " + error});
    close_fd(rtde_fd);
    close_fd(secondary);
    for (Line* l : {&dash, &grip}) {
      close_fd(l->fd);
      l->in.clear();
      for (auto& w : l->waiters) orphans.push_back(std::move(w));
      l->waiters.clear();
    }
    gripper_active = false;
    poll_outstanding = false;
    have_sample = false;
  }
  std::lock_guard lock(m);
  for (auto& w : orphans) w(std::nullopt);
}

std::optional<rtde::Package> UrBackend::Io::read_package(int fd, rtde::Framer& framer, Clock::time_point deadline, std::string& error) {
  while (true) {
    while (auto p = framer.next()) {
      if (p->type != rtde::type::text_message) return p;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd pf{fd, POLLIN, 0};
    if (left <= 0 || ::poll(&pf, 1, static_cast<int>(left)) != 1) {
      error = "RTDE: no reply within " + std::to_string(cfg.connect_timeout_s) + " s";
      return std::nullopt;
    }
    std::string bytes;
    if (!read_some(fd, bytes)) {
      error = "RTDE: the controller closed the connection during the handshake";
      return std::nullopt;
    }
    framer.feed(bytes);
  }
}

bool UrBackend::Io::rtde_handshake(int fd, std::string& error) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(cfg.connect_timeout_s));
  auto exchange = [&](const std::string& request) -> std::optional<rtde::Package> {
    if (!send_all(fd, request)) {
      error = "RTDE: send failed: " + errno_text();
      return std::nullopt;
    }
    return read_package(fd, framer, deadline, error);
  };
  auto reply = exchange(rtde::request_protocol_version(rtde::kProtocolVersion));
  if (!reply) return false;
  if (!rtde::decode_accepted(*reply, rtde::type::request_protocol_version)) {
    error = "RTDE: the controller refused protocol version 2 (update its PolyScope software)";
    return false;
  }
  if (!(reply = exchange(rtde::encode(rtde::type::get_urcontrol_version)))) return false;
  version = rtde::decode_urcontrol_version(*reply);
  if (!(reply = exchange(rtde::setup_outputs(cfg.rtde_frequency, recipe_names())))) return false;
  const auto setup = rtde::decode_setup_outputs(*reply);
  if (setup.types.size() != recipe_names().size()) {
    error = "RTDE: the output setup reply names " + std::to_string(setup.types.size()) + " types, expected " +
            std::to_string(recipe_names().size());
    return false;
  }
  for (std::size_t i = 0; i < setup.types.size(); ++i) {
    if (setup.types[i] != recipe_types()[i]) {
      error = "RTDE: output '" + recipe_names()[i] + "' has type " + setup.types[i] + ", expected " + recipe_types()[i] +
              (setup.types[i] == "NOT_FOUND" ? " (this controller version does not offer it)" : "");
      return false;
    }
  }
  recipe = setup.recipe;
  std::vector<std::string> inputs = {heartbeat_input(cfg)};
  if (cfg.speed_slider) inputs.insert(inputs.end(), {"speed_slider_mask", "speed_slider_fraction"});
  if (!(reply = exchange(rtde::setup_inputs(inputs)))) return false;
  if (!setup_heartbeat(rtde::decode_setup_inputs(*reply), error)) return false;
  if (!(reply = exchange(rtde::encode(rtde::type::start)))) return false;
  if (!rtde::decode_accepted(*reply, rtde::type::start)) {
    error = "RTDE: the controller refused to start the output stream";
    return false;
  }
  return true;
}

bool UrBackend::Io::setup_heartbeat(const rtde::OutputSetup& setup, std::string& error) {
  const std::vector<std::string> expected = cfg.speed_slider ? std::vector<std::string>{"INT32", "UINT32", "DOUBLE"}
                                                             : std::vector<std::string>{"INT32"};
  if (setup.types == expected && setup.recipe != 0) {
    input_recipe = setup.recipe;
    return true;
  }
  const std::string found = setup.types.size() == 1 ? setup.types[0] : std::to_string(setup.types.size()) + " types";
  if (setup.types.size() == expected.size()) {
    const char* names[] = {"", "speed_slider_mask", "speed_slider_fraction"};
    for (std::size_t i = 1; i < expected.size(); ++i)
      if (setup.types[i] != expected[i]) {
        error = std::string("RTDE: the speed slider input '") + names[i] + "' was refused (" + setup.types[i] + ", expected " +
                expected[i] + ")";
        if (setup.types[i] == "IN_USE") error += ": another RTDE client owns the speed slider";
        return false;
      }
  }
  const std::string heartbeat_type = setup.types.empty() ? found : setup.types[0];
  error = "RTDE: the heartbeat input '" + heartbeat_input(cfg) + "' was refused (" + heartbeat_type + ", expected INT32)";
  if (heartbeat_type == "IN_USE") error += ": another RTDE client or a fieldbus adapter writes it; choose another heartbeat_register";
  if (heartbeat_type == "NOT_FOUND") error += ": this controller version does not offer it; choose a heartbeat_register in 0..23";
  return false;
}

bool UrBackend::Io::beat() {
  const auto now = Clock::now();
  if (now < next_beat) return true;
  next_beat = std::max(next_beat + beat_period, now);
  heartbeat = heartbeat == std::numeric_limits<std::int32_t>::max() ? 0 : heartbeat + 1;
  if (!cfg.speed_slider)
    return send_all(rtde_fd, rtde::data(input_recipe, {rtde::FieldType::int32}, {{static_cast<double>(heartbeat)}}));
  double fraction = 1.0;
  {
    std::lock_guard lock(m);
    fraction = speed_fraction;
  }
  return send_all(rtde_fd, rtde::data(input_recipe, {rtde::FieldType::int32, rtde::FieldType::uint32, rtde::FieldType::float64},
                                      {{static_cast<double>(heartbeat)}, {1.0}, {fraction}}));
}

bool UrBackend::Io::read_line_blocking(int fd, std::string& buffer, std::string& line, std::string& error) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(cfg.connect_timeout_s));
  while (true) {
    if (const auto nl = buffer.find('\n'); nl != std::string::npos) {
      line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      return true;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd pf{fd, POLLIN, 0};
    if (left <= 0 || ::poll(&pf, 1, static_cast<int>(left)) != 1 || !read_some(fd, buffer)) {
      error = "dashboard: no greeting from the dashboard server";
      return false;
    }
  }
}

bool UrBackend::Io::connect_all(std::string& error) {
  framer = rtde::Framer();
  int r = connect_tcp(cfg.host, cfg.rtde_port, cfg.connect_timeout_s, error);
  if (r < 0) return false;
  try {
    if (!rtde_handshake(r, error)) {
      ::close(r);
      return false;
    }
  } catch (const rtde::ProtocolError& e) {
    error = e.what();
    ::close(r);
    return false;
  }
  const int s = connect_tcp(cfg.host, cfg.secondary_port, cfg.connect_timeout_s, error);
  if (s < 0) {
    ::close(r);
    return false;
  }
  const int d = connect_tcp(cfg.host, cfg.dashboard_port, cfg.connect_timeout_s, error);
  std::string greeting, dash_buffer;
  if (d < 0 || !read_line_blocking(d, dash_buffer, greeting, error)) {
    ::close(r);
    ::close(s);
    if (d >= 0) ::close(d);
    return false;
  }
  int g = -1;
  if (cfg.gripper && (g = connect_tcp(cfg.host, cfg.gripper_port, cfg.connect_timeout_s, error)) < 0) {
    error = "gripper (Robotiq URCap socket): " + error;
    ::close(r);
    ::close(s);
    ::close(d);
    return false;
  }
  std::lock_guard lock(m);
  rtde_fd = r;
  secondary = s;
  dash.fd = d;
  dash.in = dash_buffer;
  grip.fd = g;
  last_package = next_beat = Clock::now();
  if (g >= 0) send_line(grip, robotiq::activate(), [](const std::optional<std::string>&) {});
  return true;
}

void UrBackend::Io::on_data(const rtde::Package& p) {
  const auto d = rtde::decode_data(p, types);
  if (d.recipe != recipe) return;
  UrSample s;
  s.timestamp = d.fields[0][0];
  for (int i = 0; i < 6; ++i) {
    s.q[i] = d.fields[1][static_cast<std::size_t>(i)];
    s.qd[i] = d.fields[2][static_cast<std::size_t>(i)];
    s.tcp[static_cast<std::size_t>(i)] = d.fields[3][static_cast<std::size_t>(i)];
  }
  s.runtime_state = static_cast<int>(d.fields[4][0]);
  s.robot_mode = static_cast<int>(d.fields[5][0]);
  s.safety_mode = static_cast<int>(d.fields[6][0]);
  s.speed_scaling = d.fields[7][0];
  std::lock_guard lock(m);
  s.sequence = sample.sequence + 1;
  sample = s;
  have_sample = true;
}

void UrBackend::Io::on_line(Line& line) {
  std::size_t nl;
  while ((nl = line.in.find('\n')) != std::string::npos) {
    std::string text = line.in.substr(0, nl);
    line.in.erase(0, nl + 1);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (line.waiters.empty()) continue;  // unsolicited (a dashboard popup message)
    Reply r = std::move(line.waiters.front());
    line.waiters.pop_front();
    r(text);
  }
}

void UrBackend::Io::poll_gripper() {
  if (grip.fd < 0 || poll_outstanding) return;
  if (!gripper_active) {
    poll_outstanding = send_line(grip, robotiq::get("STA"), [this](const std::optional<std::string>& r) {
      poll_outstanding = false;
      const auto reading = r ? robotiq::parse_reading(*r) : std::nullopt;
      if (reading && reading->variable == "STA" && reading->value == 3) gripper_active = true;
    });
    return;
  }
  poll_outstanding = send_line(grip, robotiq::get("POS"), [this](const std::optional<std::string>& r) {
    const auto reading = r ? robotiq::parse_reading(*r) : std::nullopt;
    if (reading && reading->variable == "POS") gripper_pos = std::clamp(reading->value, 0, 255);
  });
  if (poll_outstanding)
    poll_outstanding = send_line(grip, robotiq::get("OBJ"), [this](const std::optional<std::string>& r) {
      const auto reading = r ? robotiq::parse_reading(*r) : std::nullopt;
      if (reading && reading->variable == "OBJ") gripper_obj = reading->value;
      ++gripper_seq;
      poll_outstanding = false;
    });
}

std::string UrBackend::Io::serve() {
  std::string junk;
  while (true) {
    if (!beat()) return "RTDE: could not send the heartbeat: " + errno_text();
    std::array<pollfd, 5> fds{};
    int n = 0;
    {
      std::lock_guard lock(m);
      if (quit) return "shut down";
      poll_gripper();
      fds[static_cast<std::size_t>(n++)] = {wake[0], POLLIN, 0};
      fds[static_cast<std::size_t>(n++)] = {rtde_fd, POLLIN, 0};
      fds[static_cast<std::size_t>(n++)] = {secondary, POLLIN, 0};
      fds[static_cast<std::size_t>(n++)] = {dash.fd, POLLIN, 0};
      if (grip.fd >= 0) fds[static_cast<std::size_t>(n++)] = {grip.fd, POLLIN, 0};
    }
    const auto to_beat = std::chrono::ceil<std::chrono::milliseconds>(next_beat - Clock::now()).count();
    if (::poll(fds.data(), static_cast<nfds_t>(n), static_cast<int>(std::max<long long>(0, to_beat))) < 0 && errno != EINTR)
      return "poll: " + errno_text();
    if (fds[0].revents) {
      char b[16];
      while (::read(wake[0], b, sizeof b) > 0) {
      }
    }
    if (fds[1].revents) {
      std::string bytes;
      if (!read_some(fds[1].fd, bytes)) return "RTDE connection closed by the controller";
      framer.feed(bytes);
      try {
        while (auto p = framer.next()) {
          if (p->type == rtde::type::data_package) on_data(*p);
          last_package = Clock::now();
        }
      } catch (const rtde::ProtocolError& e) {
        return e.what();
      }
    }
    if (fds[2].revents) {
      junk.clear();
      if (!read_some(fds[2].fd, junk)) return "secondary interface closed by the controller";
    }
    std::lock_guard lock(m);
    for (int i = 3; i < n; ++i) {
      if (!fds[static_cast<std::size_t>(i)].revents) continue;
      Line& line = i == 3 ? dash : grip;
      if (!read_some(line.fd, line.in)) return i == 3 ? "dashboard server closed the connection" : "gripper socket closed";
      on_line(line);
    }
    if (Clock::now() - last_package > std::chrono::duration<double>(cfg.stream_timeout_s))
      return "no RTDE package for " + std::to_string(cfg.stream_timeout_s) + " s";
  }
}

}  // namespace aura::action
