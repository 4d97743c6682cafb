// tests/unit/action/fake_ur_wire.hpp -- what the fake UR controller (fake_ur_controller.hpp)
// needs of sockets and of the URScript it is sent: a loopback listener, whole writes, the
// RTDE output types it serves, the numbers in a script line, and the heartbeat watchdog a
// program declares. Test support only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "aura/action/rtde.hpp"
#include "fake_ur_controller.hpp"

namespace aura::test::fake_ur {

inline constexpr int kRegisters = 48;  // RTDE input integer registers
inline constexpr int kMask = -2, kFraction = -3;  // the speed slider's inputs in a recipe

// A non-blocking loopback listener on a free port (written to `port`).
int listen_local(std::uint16_t& port);
// Writes all of `s`, waiting up to 200 ms at a time for room; gives up quietly when the peer is gone.
void send_all(int fd, const std::string& s);
std::optional<action::rtde::FieldType> output_type(const std::string& name);
// The numbers of the first [...] at or after `from` ("[1, 2, 3]").
std::vector<double> list_after(const std::string& s, std::size_t from);
// The number right after the first `key` in `s` (e.g. "a="), or `fallback`.
double keyword(const std::string& s, const std::string& key, double fallback);
// N of "input_int_register_N", or -1.
int input_register(const std::string& name);

// The heartbeat watchdog a program declares (see the header), and where its watch starts.
struct Watch {
  std::size_t declared_at = 0;
  int reg = 0;
  double timeout_s = 0.0;
  bool ends_force_mode = false;
  std::string program;
  std::int32_t last = 0;
  FakeClock::time_point changed;
};

std::optional<Watch> parse_watch(const std::string& script);

}  // namespace aura::test::fake_ur
