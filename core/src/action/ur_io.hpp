// Internal to aura_action: the UR backend's I/O thread (UrBackend::Io). It owns the
// controller's sockets -- RTDE (samples in, the heartbeat register out), the secondary
// interface (URScript programs), the dashboard server and the Robotiq gripper port --
// connects and reconnects them, and turns what arrives into UrSamples and BackendEvents
// under `m`. The backend (ur_backend.cpp) only sends through it and reads what it holds.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "aura/action/rtde.hpp"
#include "aura/action/ur_backend.hpp"

namespace aura::action {

struct UrBackend::Io {
  using Clock = std::chrono::steady_clock;
  using Reply = std::function<void(const std::optional<std::string>&)>;  // nullopt: connection lost
  struct Line {
    int fd = -1;
    std::string in;
    std::deque<Reply> waiters;
  };

  explicit Io(const UrConfig& c);
  ~Io();

  // Called with m held.
  bool send_line(Line& line, const std::string& text, Reply reply);
  bool send_script(const std::string& script);

  std::optional<std::string> request(Line& line, const std::string& command, std::unique_lock<std::mutex>& lock);

  void run();

  // Closes every connection and records why, in one step under the lock, so that sync()
  // never sees the sample gone without the reason and (after a connection that served,
  // `was_connected`) the connection_lost event.
  void close_all(const std::string& error, bool was_connected);

  // Blocks until one package other than a text message arrives (or the deadline).
  std::optional<rtde::Package> read_package(int fd, rtde::Framer& framer, Clock::time_point deadline, std::string& error);

  bool rtde_handshake(int fd, std::string& error);

  bool setup_heartbeat(const rtde::OutputSetup& setup, std::string& error);

  // Counts the heartbeat register up once per control period; false when it cannot be sent.
  // I/O thread only (rtde_fd changes only on this thread).
  bool beat();

  bool read_line_blocking(int fd, std::string& buffer, std::string& line, std::string& error);

  bool connect_all(std::string& error);

  void on_data(const rtde::Package& p);

  void on_line(Line& line);

  // Called with m held.
  void poll_gripper();

  // The connected loop; returns why it ended.
  std::string serve();

  const UrConfig cfg;
  std::vector<rtde::FieldType> types;
  std::mutex m;
  std::condition_variable cv;
  bool quit = false;
  int wake[2] = {-1, -1};
  std::thread thread;
  // Everything below is guarded by m.
  int rtde_fd = -1, secondary = -1;
  Line dash, grip;
  rtde::Framer framer;  // I/O thread only
  std::uint8_t recipe = 0, input_recipe = 0;
  const Clock::duration beat_period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg.rtde_frequency));
  Clock::time_point next_beat;     // I/O thread only
  std::int32_t heartbeat = 0;      // I/O thread only: the last value sent
  double speed_fraction = 1.0;     // guarded by m: the speed slider's value (with speed_slider)
  rtde::ControllerVersion version;
  Clock::time_point last_package;
  bool connected = false;
  std::string lost_reason = "not connected yet";
  std::vector<BackendEvent> events;
  UrSample sample;
  bool have_sample = false;
  bool gripper_active = false, poll_outstanding = false;
  int gripper_pos = 0, gripper_obj = 3;
  std::uint64_t gripper_seq = 0;
};

}  // namespace aura::action
