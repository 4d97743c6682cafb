// aura/json/pointer.hpp -- JSON Pointer (RFC 6901) tokens, as diagnostics name places.
//
// pointer_token escapes one reference token ("~" becomes "~0", "/" becomes "~1");
// child_pointer appends a member name or an array index to a pointer ("" is the root).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace aura::json {

std::string pointer_token(std::string_view token);
std::string child_pointer(std::string_view pointer, std::string_view key);
std::string child_pointer(std::string_view pointer, std::size_t index);

}  // namespace aura::json
