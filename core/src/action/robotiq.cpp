#include "aura/action/robotiq.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace aura::action::robotiq {

std::uint8_t position_byte(double closure) {
  if (!(closure >= 0.0)) closure = 0.0;  // NaN too
  return static_cast<std::uint8_t>(std::lround(std::min(closure, 1.0) * 255.0));
}

double closure_of(std::uint8_t position) { return static_cast<double>(position) / 255.0; }

std::string activate() { return "SET ACT 1\n"; }

std::string go_to(std::uint8_t position, std::uint8_t speed, std::uint8_t force) {
  return "SET POS " + std::to_string(position) + " SPE " + std::to_string(speed) + " FOR " + std::to_string(force) + " GTO 1\n";
}

std::string get(std::string_view variable) { return "GET " + std::string(variable) + "\n"; }

std::optional<Reading> parse_reading(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' ')) line.remove_suffix(1);
  const std::size_t space = line.find(' ');
  if (space == std::string_view::npos || space == 0) return std::nullopt;
  Reading r;
  r.variable = std::string(line.substr(0, space));
  const std::string_view number = line.substr(space + 1);
  const auto res = std::from_chars(number.data(), number.data() + number.size(), r.value);
  if (res.ec != std::errc() || res.ptr != number.data() + number.size()) return std::nullopt;
  for (const char c : r.variable)
    if (c < 'A' || c > 'Z') return std::nullopt;
  return r;
}

}  // namespace aura::action::robotiq
