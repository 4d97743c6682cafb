#include "aura/json/pointer.hpp"

namespace aura::json {

std::string pointer_token(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string child_pointer(std::string_view pointer, std::string_view key) {
  std::string out(pointer);
  out.append("/").append(pointer_token(key));
  return out;
}

std::string child_pointer(std::string_view pointer, std::size_t index) {
  std::string out(pointer);
  out.append("/").append(std::to_string(index));
  return out;
}

}  // namespace aura::json
