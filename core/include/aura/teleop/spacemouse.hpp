// aura/teleop/spacemouse.hpp -- a 3Dconnexion SpaceMouse as a teleoperation input, through
// libspnav and the spacenavd daemon's UNIX socket (Debian libspnav-dev, spacenavd).
//
// A SpaceMouse connects to spacenavd with libspnav (protocol v1 when the daemon speaks it:
// then it names itself, asks for motion, button and device events and reads the device's
// name), and a reader thread turns what the daemon sends into SpaceMouseUpdates: one per
// button edge, one per batch of motion events (the latest reading), and, between events,
// the latest reading again every 1/rate_hz, so the consumer sees a live stream while the
// connection is alive. The deadman is "the connection is alive": a released cap springs
// back to zero, so its twist is zero. When the daemon closes the socket or it fails, the
// callback gets one last update (lost = true, deadman false, zero twist, the reason) and the
// thread ends; a removed device zeroes the reading (the stream goes on, twist zero).
//
// libspnav keeps one connection per process, so at most one SpaceMouse may exist at a time
// (a second one throws). The daemon's socket: config.socket, else $SPNAV_SOCKET, else
// spacenavd's /var/run/spnav.sock. The constructor first connects to that path itself (for
// a clear error), then sets SPNAV_SOCKET to it for spnav_open (the path libspnav tries
// first; it takes no path argument) and restores the variable.
//
// THREAD: construct and destroy from one thread; setenv is process-global, so no other
// thread may read or write the environment while the constructor runs. The callback runs on
// the reader thread, one update at a time; it must not destroy the SpaceMouse (exceptions
// it throws are logged and dropped). connected(), protocol(), device() and socket() may be
// called from any thread. The destructor stops and joins the thread (no final update).
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include <Eigen/Core>

#include "aura/teleop/teleop_input.hpp"

namespace aura::teleop {

// The device frame is libspnav's (spacenavd maps every USB SpaceMouse onto it): x right,
// y up, z away from the user (a left-handed frame), and rx ry rz the rotations about those
// axes (right-hand rule about right, up and away). Robot twist component i (vx vy vz wx wy
// wz) is axis_sign[i] * reading[axis_map[i]], reading = x y z rx ry rz. The default puts
// the robot's +x away from the operator, +y to their left, +z up (operator behind the base,
// facing its +x): vx = z, vy = -x, vz = y, wx = rz, wy = -rx, wz = ry. An operator facing
// the robot (its +x towards them) uses axis_sign {-1, 1, 1, -1, 1, 1}.
struct SpaceMouseConfig {
  std::string socket;                   // "" = $SPNAV_SOCKET, else /var/run/spnav.sock
  std::string client_name = "aura";     // how spacenavd lists this client (protocol v1)
  double full_scale = 350.0;            // axis reading at full deflection
  double deadband = 0.05;               // fraction of full scale read as zero, [0, 1)
  double max_linear_velocity = 0.1;     // m/s at full deflection
  double max_angular_velocity = 0.4;    // rad/s at full deflection
  std::array<int, 6> axis_map{2, 0, 1, 5, 3, 4};    // device axis per robot axis, 0..5
  std::array<int, 6> axis_sign{1, -1, 1, 1, -1, 1};  // +1 or -1 per robot axis
  double rate_hz = 100.0;               // how often the latest reading is forwarded, (0, 1000]
};

// Throws std::invalid_argument naming the first field out of range.
void validate(const SpaceMouseConfig& config);

// The twist for one reading: per device axis, |reading| / full_scale clamped to 1, zero up
// to the deadband and rescaled above it (so the output starts at 0 at the deadband's edge
// and reaches 1 at full deflection), times the axis' maximum velocity, then mapped and signed
// as above. Throws std::invalid_argument for an invalid config (see validate).
Eigen::Matrix<double, 6, 1> twist_from_axes(const std::array<int, 6>& axes, const SpaceMouseConfig& config);

struct SpaceMouseUpdate {
  TeleopInput input;                             // twist from `axes`; deadman = connected
  std::array<int, 6> axes{};                     // the latest raw reading: x y z rx ry rz
  std::optional<std::pair<int, bool>> button;    // an edge: button number, pressed
  bool lost = false;                             // the connection ended (the last update)
  std::string reason;                            // why, when lost
};

class SpaceMouse {
 public:
  using Callback = std::function<void(const SpaceMouseUpdate&)>;

  // Throws std::invalid_argument for a bad config or an empty callback, std::runtime_error
  // when another SpaceMouse exists or spacenavd cannot be reached ("SpaceMouse: cannot
  // connect to spacenavd at <path>: <reason>; is spacenavd running? ...").
  SpaceMouse(SpaceMouseConfig config, Callback on_update);
  ~SpaceMouse();
  SpaceMouse(const SpaceMouse&) = delete;
  SpaceMouse& operator=(const SpaceMouse&) = delete;

  bool connected() const { return connected_.load(); }
  int protocol() const { return protocol_; }              // spacenavd protocol served (0 or 1)
  const std::string& device() const { return device_; }    // as in TeleopInput::device
  const std::string& socket() const { return socket_; }    // the path connected to

 private:
  void run();
  bool drain();
  void emit(const std::optional<std::pair<int, bool>>& button);
  void lose(const std::string& reason);
  void deliver(const SpaceMouseUpdate& update);

  SpaceMouseConfig config_;
  Callback on_update_;
  std::string socket_;
  std::string device_ = "spacemouse";
  int protocol_ = 0;
  int fd_ = -1;                  // libspnav's socket (spnav_fd); libspnav owns it
  std::array<int, 6> axes_{};    // reader thread only
  std::atomic<bool> connected_{false};
  std::atomic<bool> stop_{false};
  std::thread reader_;
};

}  // namespace aura::teleop
