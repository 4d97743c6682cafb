// Internal to aura_task: numeric helpers on task values shared by value.cpp and the
// condition language (expression.cpp).
#pragma once

#include <string>

#include "aura/task/expression.hpp"

namespace aura::task::detail {

// Shortest round-trip text, with ".0" on whole finite numbers ("2.0", "0.25", "inf").
std::string format_double(double v);
bool is_numeric(ValueType t);  // integer or number
double as_double(const Value& v);  // an integer or number Value

}  // namespace aura::task::detail
