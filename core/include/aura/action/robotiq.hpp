// aura/action/robotiq.hpp -- the Robotiq gripper URCap's socket protocol (TCP 63352).
//
// ASCII, one command per line ending in '\n', one reply line each:
//   SET ACT 1                       -> ack        activate (a full open/close calibration stroke)
//   SET POS p SPE s FOR f GTO 1     -> ack        go to position p at speed s, force f (0..255)
//   GET POS | GET STA | GET OBJ     -> "POS 12" / "STA 3" / "OBJ 3"
// Position 0 is fully open and 255 fully closed (2F-85/2F-140). STA 3 = activation complete.
// OBJ: 0 moving, 1 stopped on an object while opening, 2 while closing, 3 at the requested
// position with no object.
// gripper(p) of .prog is a closure in [0 open, 1 closed]: position_byte(p) = round(255 p).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace aura::action::robotiq {

std::uint8_t position_byte(double closure);  // clamps to [0, 1]
double closure_of(std::uint8_t position);

std::string activate();  // "SET ACT 1\n"
std::string go_to(std::uint8_t position, std::uint8_t speed, std::uint8_t force);
std::string get(std::string_view variable);  // "GET POS\n"

// "POS 128" -> {"POS", 128}; nullopt for anything else (including "ack").
struct Reading {
  std::string variable;
  int value = 0;
};
std::optional<Reading> parse_reading(std::string_view line);

}  // namespace aura::action::robotiq
