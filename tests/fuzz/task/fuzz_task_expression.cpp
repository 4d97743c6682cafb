// Fuzzes the expression language: parse, bind against a fixed set of field types,
// evaluate over a fixed world, render, and re-parse the rendering (which must succeed and
// mean the same). Only ExpressionError may escape parse().
#include <cstddef>
#include <cstdint>
#include <string>

#include "aura/task/expression.hpp"

namespace {

using namespace aura::task;

class Types final : public FieldTypeResolver {
 public:
  std::optional<FieldType> type_of(std::string_view field) const override {
    if (field == "flag") return FieldType{ValueType::boolean, {}, {}, {}};
    if (field == "count") return FieldType{ValueType::integer, {}, 0.0, 4.0};
    if (field == "ratio") return FieldType{ValueType::number, {}, 0.0, 1.0};
    if (field == "a.location") return FieldType{ValueType::string, {"here", "there", "unknown"}, {}, {}};
    if (field == "name") return FieldType{ValueType::string, {}, {}, {}};
    return std::nullopt;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Expression expression;
  try {
    expression = Expression::parse(text);
  } catch (const ExpressionError& e) {
    if (e.column() < 1 || static_cast<std::size_t>(e.column()) > text.size() + 1) __builtin_trap();
    return 0;
  }
  Types types;
  const bool clean = expression.bind(types).empty();
  MapResolver world({{"flag", true}, {"count", std::int64_t{2}}, {"ratio", 0.25}, {"a.location", std::string("here")}});
  const Evaluation result = expression.evaluate(world);
  const std::string canonical = expression.to_string();
  Expression again = Expression::parse(canonical);  // a rendering always parses
  again.bind(types);
  if (clean && again.evaluate(world).holds != result.holds) __builtin_trap();
  (void)expression.fields();
  (void)expression.as_assignments();
  return 0;
}
