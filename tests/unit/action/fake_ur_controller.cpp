#include "fake_ur_controller.hpp"
#include "fake_ur_wire.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "aura/action/kinematics.hpp"
#include "aura/action/rtde.hpp"
#include "aura/action/urscript.hpp"

namespace aura::test {

namespace rtde = action::rtde;
using action::Joints;


using namespace fake_ur;


struct FakeUrController::Impl {
  enum class Kind { rtde, secondary, dashboard, gripper };
  struct Client {
    int fd;
    Kind kind;
    std::string in;
    rtde::Framer framer;
    bool streaming = false;
    std::vector<rtde::FieldType> types;
    std::vector<std::string> names;
    std::vector<int> inputs;  // the input recipe: register numbers, kMask, kFraction (empty: none set up)
    std::vector<rtde::FieldType> input_types;
  };

  FakeUrOptions options;
  mutable std::mutex m;
  std::thread thread;
  bool quit = false, refuse = false, drop = false;
  int listeners[4] = {-1, -1, -1, -1};
  std::uint16_t ports[4] = {0, 0, 0, 0};
  std::vector<Client> clients;
  double frequency = 125.0;

  // the simulated robot
  Joints q, qd = Joints::Zero();
  std::optional<Joints> target;
  double joint_speed = 1.0;
  std::optional<Joints> speed;  // a running speedj: its joint velocities
  double speed_acceleration = 0.0, speed_left = 0.0;  // its a; simulated s of its hold left
  bool force = false;
  int safety = 1;
  double stop_age = 0.0;  // simulated s since the protective stop
  int robot_mode = 7;  // RUNNING
  double gripper = 0.0, gripper_target = 0.0;
  int sta = 0;
  double activation_left = 0.0;
  std::uint64_t tick_count = 0;
  std::vector<std::string> scripts, dashboard, gripper_log;
  std::int32_t registers[kRegisters] = {};
  std::optional<Watch> watch;  // the running program's watchdog
  std::vector<RegisterWrite> writes;
  std::vector<WatchdogStop> stops;
  std::uint32_t slider_mask = 0;
  double slider_fraction = 1.0;
  std::vector<SliderWrite> slider_log;
  double slider() const { return slider_mask == 1 ? std::clamp(slider_fraction, 0.0, 1.0) : 1.0; }

  explicit Impl(FakeUrOptions o) : options(std::move(o)), q(options.initial) {
    for (int i = 0; i < 4; ++i) listeners[i] = listen_local(ports[i]);
    thread = std::thread([this] { run(); });
  }
  ~Impl() {
    {
      std::lock_guard lock(m);
      quit = true;
    }
    thread.join();
    for (auto& c : clients) ::close(c.fd);
    for (int fd : listeners) ::close(fd);
  }

  void accept_all() {
    for (int i = 0; i < 4; ++i) {
      while (true) {
        const int fd = ::accept4(listeners[i], nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) break;
        if (refuse) {
          ::close(fd);
          continue;
        }
        Client c{fd, static_cast<Kind>(i), {}, {}, false, {}, {}, {}, {}};
        if (c.kind == Kind::dashboard) send_all(fd, "Connected: Universal Robots Dashboard Server\n");
        if (c.kind == Kind::rtde) send_all(fd, rtde::text_message({"fake controller ready", "FAKE", 3}));
        clients.push_back(std::move(c));
      }
    }
  }

  void on_rtde(Client& c, const rtde::Package& p) {
    switch (p.type) {
      case rtde::type::request_protocol_version:
        send_all(c.fd, rtde::accepted(p.type, rtde::decode_protocol_request(p) == 2));
        break;
      case rtde::type::get_urcontrol_version: send_all(c.fd, rtde::urcontrol_version({5, 11, 0, 108})); break;
      case rtde::type::setup_outputs: {
        const auto request = rtde::decode_setup_outputs_request(p);
        std::vector<std::string> types;
        c.types.clear();
        c.names = request.names;
        for (const auto& n : request.names) {
          const auto t = output_type(n);
          types.push_back(t ? rtde::to_string(*t) : "NOT_FOUND");
          if (t) c.types.push_back(*t);
        }
        frequency = request.frequency;
        send_all(c.fd, rtde::setup_outputs_reply(1, types));
        break;
      }
      case rtde::type::setup_inputs: {
        std::vector<std::string> types;
        c.inputs.clear();
        c.input_types.clear();
        bool ok = true;
        for (const auto& name : rtde::decode_setup_inputs_request(p)) {
          const int n = name == "speed_slider_mask" ? kMask : name == "speed_slider_fraction" ? kFraction : input_register(name);
          const auto& used = options.registers_in_use;
          if (n == kMask || n == kFraction) {
            types.push_back(options.slider_in_use ? "IN_USE" : n == kMask ? "UINT32" : "DOUBLE");
          } else {
            types.push_back(n < 0 ? "NOT_FOUND" : std::find(used.begin(), used.end(), n) != used.end() ? "IN_USE" : "INT32");
          }
          ok = ok && types.back() != "IN_USE" && types.back() != "NOT_FOUND";
          c.inputs.push_back(n);
          c.input_types.push_back(n == kMask ? rtde::FieldType::uint32 : n == kFraction ? rtde::FieldType::float64 : rtde::FieldType::int32);
        }
        if (!ok) c.inputs.clear();
        send_all(c.fd, rtde::setup_inputs_reply(ok ? 1 : 0, types));
        break;
      }
      case rtde::type::data_package: {
        // Only the input recipe set up (id 1) is applied; anything else the controller ignores.
        if (c.inputs.empty() || p.payload.empty() || p.payload[0] != 1) break;
        const auto d = rtde::decode_data(p, c.input_types);
        const auto now = FakeClock::now();
        std::uint32_t mask = slider_mask;
        double fraction = slider_fraction;
        for (std::size_t i = 0; i < c.inputs.size(); ++i) {
          if (c.inputs[i] == kMask) {
            mask = static_cast<std::uint32_t>(d.fields[i][0]);
          } else if (c.inputs[i] == kFraction) {
            fraction = d.fields[i][0];
          } else {
            registers[c.inputs[i]] = static_cast<std::int32_t>(d.fields[i][0]);
            writes.push_back({now, c.inputs[i], registers[c.inputs[i]]});
          }
        }
        if (mask != slider_mask || fraction != slider_fraction) {
          slider_mask = mask;
          slider_fraction = fraction;
          slider_log.push_back({now, mask, fraction});
        }
        break;
      }
      case rtde::type::start:
        c.streaming = true;
        send_all(c.fd, rtde::accepted(p.type, true));
        break;
      case rtde::type::pause:
        c.streaming = false;
        send_all(c.fd, rtde::accepted(p.type, true));
        break;
      default: break;
    }
  }

  void run_script(const std::string& program) {
    scripts.push_back(program);
    target.reset();
    speed.reset();
    force = false;
    watch.reset();
    if (safety != 1 || robot_mode != 7) return;  // no program runs during a protective stop or powered off
    auto w = parse_watch(program);
    const std::string script = w ? program.substr(0, w->declared_at) : program;  // the motion, before the watch
    if (const auto at = script.find("movej("); at != std::string::npos) {
      const auto v = list_after(script, at);
      if (v.size() == 6) target = Eigen::Map<const Joints>(v.data());
      joint_speed = keyword(script, "v=", 1.05);
    } else if (const auto at = script.find("movel(p["); at != std::string::npos) {
      const auto v = list_after(script, at);
      if (v.size() == 6) {
        const action::Pose pose = action::urscript::from_ur_pose({v[0], v[1], v[2], v[3], v[4], v[5]});
        target = action::ur5::closest_solution(action::to_isometry(pose), q, action::JointLimits::ur5());
      }
      joint_speed = keyword(script, "v=", 0.25) / 0.25 * 1.05;
    } else if (const auto at = script.find("speedj("); at != std::string::npos) {
      const auto v = list_after(script, at);
      const std::string args = script.substr(at);
      if (v.size() == 6) speed = Eigen::Map<const Joints>(v.data());
      speed_acceleration = keyword(args, "a=", 1.4);
      speed_left = keyword(args, "t=", 0.0);
    } else if (script.find("end_force_mode()") != std::string::npos) {
      force = false;
    } else if (script.find("force_mode(") != std::string::npos) {
      force = true;
    }
    if (w && (target || force || speed)) {
      w->last = registers[w->reg];
      w->changed = FakeClock::now();
      watch = std::move(w);
    }
  }

  // One control cycle of the running program's watch loop.
  void check_watchdog(FakeClock::time_point now) {
    if (!watch) return;
    if (!target && !force && !speed) {  // the program ended
      watch.reset();
      return;
    }
    if (registers[watch->reg] != watch->last) {
      watch->last = registers[watch->reg];
      watch->changed = now;
      return;
    }
    if (now - watch->changed <= std::chrono::duration<double>(watch->timeout_s)) return;
    stops.push_back({now, watch->changed, watch->program, watch->ends_force_mode && force, q});
    target.reset();  // stopj, then halt: the program ends, and force mode with it
    speed.reset();
    force = false;
    qd.setZero();
    watch.reset();
  }

  void on_secondary(Client& c) {
    std::size_t end;
    while ((end = c.in.find("\nend\n")) != std::string::npos) {
      run_script(c.in.substr(0, end + 5));
      c.in.erase(0, end + 5);
    }
  }

  std::string dashboard_reply(const std::string& cmd) {
    dashboard.push_back(cmd);
    if (cmd == "stop") {
      const bool was = target.has_value() || speed.has_value() || force;
      target.reset();
      speed.reset();
      force = false;
      return was ? "Stopped" : "Failed to execute: stop";
    }
    if (cmd == "robotmode") return robot_mode == 7 ? "Robotmode: RUNNING" : robot_mode == 3 ? "Robotmode: POWER_OFF" : "Robotmode: IDLE";
    if (cmd == "safetystatus") return "Safetystatus: " + action::ur_safety_mode_name(safety);
    if (cmd == "unlock protective stop") {
      if (safety != 3 || stop_age < options.unlock_delay_s)
        return "Cannot unlock protective stop until 5s after occurrence. Always inspect cause of protective stop before unlocking";
      safety = 1;
      return "Protective stop releasing";
    }
    if (cmd == "power on") {
      if (robot_mode == 3 && safety != 6 && safety != 7) robot_mode = 5;  // IDLE: powered, brakes engaged
      return "Powering on";
    }
    if (cmd == "brake release") {
      if (robot_mode == 5) robot_mode = 7;
      return "Brake releasing";
    }
    if (cmd == "close safety popup") return "closing safety popup";
    return "could not understand: '" + cmd + "'";
  }

  std::string gripper_reply(const std::string& cmd) {
    gripper_log.push_back(cmd);
    if (cmd == "SET ACT 1") {
      if (sta != 3) {
        sta = 1;
        activation_left = options.activation_s;
      }
      return "ack";
    }
    if (cmd == "SET GTO 0") {
      gripper_target = gripper;
      return "ack";
    }
    if (cmd.rfind("SET POS ", 0) == 0) {
      if (sta != 3) return "ack";  // ignored until activated, as the real one
      gripper_target = std::clamp(std::atof(cmd.c_str() + 8), 0.0, 255.0);
      return "ack";
    }
    if (cmd == "GET POS") return "POS " + std::to_string(static_cast<int>(std::lround(gripper)));
    if (cmd == "GET STA") return "STA " + std::to_string(sta);
    if (cmd == "GET OBJ") return std::string("OBJ ") + (std::abs(gripper - gripper_target) > 0.5 ? "0" : "3");
    if (cmd == "GET ACT") return std::string("ACT ") + (sta == 0 ? "0" : "1");
    return "?";
  }

  void on_lines(Client& c) {
    std::size_t nl;
    while ((nl = c.in.find('\n')) != std::string::npos) {
      std::string line = c.in.substr(0, nl);
      c.in.erase(0, nl + 1);
      send_all(c.fd, (c.kind == Kind::dashboard ? dashboard_reply(line) : gripper_reply(line)) + "\n");
    }
  }

  void step(double dt) {
    const Joints before = q;
    if (target && safety == 1 && robot_mode == 7 && !options.never_arrive) {
      const Joints delta = *target - q;
      const double far = delta.cwiseAbs().maxCoeff();
      const double reach = joint_speed * slider() * dt;
      if (far <= reach) {
        q = *target;
        target.reset();
      } else {
        q += delta * (reach / far);
      }
    }
    if (speed && safety == 1 && robot_mode == 7) {
      if (speed_left <= 0.0) {  // the hold ran out: the program's stopj, then it ends
        speed.reset();
      } else {
        const double f = slider();
        const double dv = speed_acceleration * f * f * dt;
        for (int i = 0; i < 6; ++i) qd[i] += std::clamp((*speed)[i] * f - qd[i], -dv, dv);
        q += qd * dt;
        speed_left -= dt;
      }
    }
    qd = (q - before) / dt;
    if (safety == 3) stop_age += dt;
    if (sta == 1 && (activation_left -= dt) <= 0) sta = 3;
    const double rate = 255.0 / options.gripper_stroke_s * dt;
    if (std::abs(gripper_target - gripper) <= rate) gripper = gripper_target;
    else gripper += gripper_target > gripper ? rate : -rate;
    ++tick_count;
  }

  std::vector<double> field(const std::string& name) {
    if (name == "timestamp") return {static_cast<double>(tick_count) / frequency};
    if (name == "actual_q") return {q.data(), q.data() + 6};
    if (name == "actual_qd") return {qd.data(), qd.data() + 6};
    if (name == "actual_TCP_pose") {
      const auto p = action::urscript::to_ur_pose(action::to_pose(action::ur5::forward(q)));
      return {p.begin(), p.end()};
    }
    if (name == "runtime_state") return {(target || force || speed) ? 2.0 : 1.0};
    if (name == "robot_mode") return {static_cast<double>(robot_mode)};
    if (name == "safety_mode") return {static_cast<double>(safety)};
    if (name == "speed_scaling") return {slider()};
    return {};
  }

  void stream() {
    for (auto& c : clients) {
      if (c.kind != Kind::rtde || !c.streaming) continue;
      std::vector<std::vector<double>> values;
      for (const auto& n : c.names)
        if (output_type(n)) values.push_back(field(n));
      send_all(c.fd, rtde::data(1, c.types, values));
    }
  }

  void run() {
    auto next = std::chrono::steady_clock::now();
    while (true) {
      std::vector<pollfd> fds;
      {
        std::lock_guard lock(m);
        if (quit) return;
        if (drop) {
          for (auto& c : clients) ::close(c.fd);
          clients.clear();
          drop = false;
        }
        for (int fd : listeners) fds.push_back({fd, POLLIN, 0});
        for (auto& c : clients) fds.push_back({c.fd, POLLIN, 0});
      }
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next - std::chrono::steady_clock::now()).count();
      ::poll(fds.data(), fds.size(), static_cast<int>(std::max<long>(0, wait)));
      std::lock_guard lock(m);
      accept_all();
      for (std::size_t i = 0; i < clients.size();) {
        Client& c = clients[i];
        const std::size_t k = i + 4;
        bool closed = false;
        if (k < fds.size() && fds[k].fd == c.fd && fds[k].revents) {
          char b[4096];
          const ssize_t n = ::recv(c.fd, b, sizeof b, 0);
          if (n == 0 || (n < 0 && errno != EAGAIN)) closed = true;
          else if (n > 0) {
            if (c.kind == Kind::rtde) {
              c.framer.feed({b, static_cast<std::size_t>(n)});
              try {
                while (auto p = c.framer.next()) on_rtde(c, *p);
              } catch (const rtde::ProtocolError&) {
                closed = true;
              }
            } else {
              c.in.append(b, static_cast<std::size_t>(n));
              if (c.kind == Kind::secondary) on_secondary(c);
              else on_lines(c);
            }
          }
        }
        if (closed) {
          ::close(c.fd);
          clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(i));
          fds.erase(fds.begin() + static_cast<std::ptrdiff_t>(k));
        } else {
          ++i;
        }
      }
      const auto now = std::chrono::steady_clock::now();
      if (now >= next) {
        check_watchdog(now);
        const double dt = 1.0 / frequency;
        step(dt * options.time_scale);
        stream();
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(dt));
        if (next < now) next = now;  // a loaded machine: no burst of catch-up packages
      }
    }
  }
};

FakeUrController::FakeUrController(FakeUrOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
FakeUrController::~FakeUrController() = default;

action::UrConfig FakeUrController::backend_config() const {
  action::UrConfig c;
  c.host = "127.0.0.1";
  c.rtde_port = impl_->ports[0];
  c.secondary_port = impl_->ports[1];
  c.dashboard_port = impl_->ports[2];
  c.gripper_port = impl_->ports[3];
  c.rtde_frequency = 500;
  c.connect_timeout_s = 1.0;
  c.reconnect_interval_s = 0.05;
  c.stream_timeout_s = 1.0;
  c.heartbeat_timeout_s = 1.0;  // as lenient as the stream timeout: a loaded test machine stalls threads
  return c;
}

void FakeUrController::protective_stop() {
  std::lock_guard lock(impl_->m);
  impl_->safety = 3;
  impl_->stop_age = 0.0;
  impl_->target.reset();
  impl_->speed.reset();
  impl_->force = false;
}

void FakeUrController::emergency_stop() {
  std::lock_guard lock(impl_->m);
  impl_->safety = 7;  // ROBOT_EMERGENCY_STOP
  impl_->robot_mode = 3;
  impl_->target.reset();
  impl_->speed.reset();
  impl_->force = false;
}

void FakeUrController::release_emergency_stop() {
  std::lock_guard lock(impl_->m);
  if (impl_->safety == 7) impl_->safety = 1;
}

int FakeUrController::robot_mode() const {
  std::lock_guard lock(impl_->m);
  return impl_->robot_mode;
}

void FakeUrController::power_off() {
  std::lock_guard lock(impl_->m);
  impl_->robot_mode = 3;
  impl_->target.reset();
  impl_->speed.reset();
  impl_->force = false;
}

void FakeUrController::drop_connections(bool refuse) {
  std::lock_guard lock(impl_->m);
  impl_->drop = true;
  impl_->refuse = refuse;
}

void FakeUrController::send_malformed_rtde() {
  std::lock_guard lock(impl_->m);
  for (auto& c : impl_->clients)
    if (c.kind == Impl::Kind::rtde) send_all(c.fd, std::string("\x00\x01U", 3));
}

void FakeUrController::accept_connections() {
  std::lock_guard lock(impl_->m);
  impl_->refuse = false;
}

Joints FakeUrController::joints() const {
  std::lock_guard lock(impl_->m);
  return impl_->q;
}
bool FakeUrController::moving() const {
  std::lock_guard lock(impl_->m);
  return impl_->target.has_value() || impl_->speed.has_value();
}
bool FakeUrController::force_mode() const {
  std::lock_guard lock(impl_->m);
  return impl_->force;
}
int FakeUrController::gripper_position() const {
  std::lock_guard lock(impl_->m);
  return static_cast<int>(std::lround(impl_->gripper));
}
int FakeUrController::safety_mode() const {
  std::lock_guard lock(impl_->m);
  return impl_->safety;
}
std::uint64_t FakeUrController::ticks() const {
  std::lock_guard lock(impl_->m);
  return impl_->tick_count;
}
std::vector<std::string> FakeUrController::scripts() const {
  std::lock_guard lock(impl_->m);
  return impl_->scripts;
}
std::vector<std::string> FakeUrController::dashboard_commands() const {
  std::lock_guard lock(impl_->m);
  return impl_->dashboard;
}
std::vector<std::string> FakeUrController::gripper_commands() const {
  std::lock_guard lock(impl_->m);
  return impl_->gripper_log;
}
std::vector<RegisterWrite> FakeUrController::register_writes() const {
  std::lock_guard lock(impl_->m);
  return impl_->writes;
}
std::vector<SliderWrite> FakeUrController::slider_writes() const {
  std::lock_guard lock(impl_->m);
  return impl_->slider_log;
}
std::vector<WatchdogStop> FakeUrController::watchdog_stops() const {
  std::lock_guard lock(impl_->m);
  return impl_->stops;
}

}  // namespace aura::test
