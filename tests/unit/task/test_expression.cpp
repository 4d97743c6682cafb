// The condition language: parsing (with columns), binding against field types, evaluation.
#include <catch2/catch.hpp>

#include "aura/task/expression.hpp"

using namespace aura::task;

namespace {
// A small field universe: a boolean, an integer with bounds, an enum-like string, a location.
class Types final : public FieldTypeResolver {
 public:
  std::optional<FieldType> type_of(std::string_view field) const override {
    if (field == "resin_added") return FieldType{ValueType::boolean, {}, {}, {}};
    if (field == "layers_placed") return FieldType{ValueType::integer, {}, 0.0, 4.0};
    if (field == "confidence") return FieldType{ValueType::number, {}, 0.0, 1.0};
    if (field == "resin_bottle.location" || field == "hardener_bottle.location")
      return FieldType{ValueType::string, {"storage_area", "workplace", "human", "robot", "unknown"}, {}, {}};
    if (field == "note") return FieldType{ValueType::string, {}, {}, {}};
    return std::nullopt;
  }
};

Expression bound(const std::string& text) {
  Expression e = Expression::parse(text);
  Types types;
  auto issues = e.bind(types);
  INFO(text);
  for (const auto& issue : issues) INFO(issue.column << ": " << issue.message);
  REQUIRE(issues.empty());
  return e;
}

int error_column(const std::string& text) {
  try {
    Expression::parse(text);
  } catch (const ExpressionError& e) {
    return e.column();
  }
  return -1;
}
}  // namespace

TEST_CASE("expressions evaluate comparisons, lists and boolean logic", "[task][expression]") {
  MapResolver world({{"resin_added", false},
                     {"layers_placed", std::int64_t{2}},
                     {"confidence", 0.75},
                     {"resin_bottle.location", std::string("storage_area")},
                     {"hardener_bottle.location", std::string("workplace")},
                     {"note", std::string("a b")}});
  CHECK(bound("resin_bottle.location == storage_area and resin_added == false").holds(world));
  CHECK_FALSE(bound("resin_bottle.location == workplace").holds(world));
  CHECK(bound("layers_placed >= 2 and layers_placed < 3").holds(world));
  CHECK_FALSE(bound("layers_placed > 2").holds(world));
  CHECK(bound("confidence <= 0.75 and confidence > 0.5").holds(world));
  CHECK(bound("layers_placed != 3").holds(world));
  CHECK(bound("hardener_bottle.location in [workplace, human]").holds(world));
  CHECK_FALSE(bound("hardener_bottle.location in [storage_area, \"robot\"]").holds(world));
  CHECK(bound("not resin_added").holds(world));
  CHECK(bound("resin_added or (layers_placed == 2 and not (confidence < 0.5))").holds(world));
  CHECK(bound("note == 'a b'").holds(world));
  // a name on the right that is a field compares field with field
  CHECK_FALSE(bound("resin_bottle.location == hardener_bottle.location").holds(world));
  // integer field against a double literal compares numerically
  CHECK(bound("layers_placed == 2.0").holds(world));
}

TEST_CASE("evaluation reports the facts it read and treats unknown fields as unknown", "[task][expression]") {
  MapResolver world({{"resin_added", true}});
  Expression e = bound("resin_added == true and layers_placed >= 1");
  Evaluation result = e.evaluate(world);
  CHECK_FALSE(result.holds);
  CHECK(result.unknown);
  REQUIRE(result.facts.size() == 2);
  CHECK(result.facts[0].field == "resin_added");
  CHECK(result.facts[0].value == std::optional<Value>(true));
  CHECK(result.facts[1].field == "layers_placed");
  CHECK_FALSE(result.facts[1].value.has_value());
  // not(unknown) stays unknown: a missing field never makes a negation hold
  CHECK_FALSE(bound("not (layers_placed >= 1)").holds(world));
  // ... but a definite false in a conjunction decides it
  Evaluation decided = bound("resin_added == false and layers_placed >= 1").evaluate(world);
  CHECK_FALSE(decided.holds);
  CHECK_FALSE(decided.unknown);
}

TEST_CASE("the map form is a conjunction of equalities and yields assignments", "[task][expression]") {
  Expression e = Expression::all_equal({{"resin_bottle.location", std::string("workplace")}, {"resin_added", true}});
  Types types;
  CHECK(e.bind(types).empty());
  MapResolver world({{"resin_bottle.location", std::string("workplace")}, {"resin_added", true}});
  CHECK(e.holds(world));
  world.set("resin_added", false);
  CHECK_FALSE(e.holds(world));
  auto assignments = e.as_assignments();
  REQUIRE(assignments);
  REQUIRE(assignments->size() == 2);
  CHECK((*assignments)[0].first == "resin_bottle.location");
  CHECK(std::get<std::string>((*assignments)[0].second) == "workplace");
  CHECK(Expression().always_true());
  CHECK(Expression().holds(world));
  CHECK_FALSE(bound("layers_placed >= 1").as_assignments());
  auto parsed = bound("resin_bottle.location == workplace and resin_added == true").as_assignments();
  REQUIRE(parsed);
  CHECK(std::get<std::string>((*parsed)[0].second) == "workplace");
}

TEST_CASE("syntax errors point at the column of the mistake", "[task][expression]") {
  CHECK(error_column("resin_added = true") == 13);
  CHECK(error_column("resin_added == ") == 16);
  CHECK(error_column("(layers_placed > 1") == 19);
  CHECK(error_column("a in [x, y") == 11);
  CHECK(error_column("a in []") == 7);
  CHECK(error_column("a == \"open") == 6);
  CHECK(error_column("a && b") == 3);
  CHECK(error_column("a == 1 b") == 8);
  CHECK(error_column("") == 1);
  CHECK(error_column("a == 12abc") == 8);
  CHECK(error_column("obj. == 1") == 5);
  std::string deep(200, '(');
  CHECK(error_column(deep + "a" + std::string(200, ')')) > 0);
  try {
    Expression::parse("resin_added = true");
    FAIL("expected an error");
  } catch (const ExpressionError& e) {
    CHECK(std::string(e.detail()).find("expected '=='") != std::string::npos);
  }
}

TEST_CASE("binding reports unknown fields, type mismatches and disallowed values with columns", "[task][expression]") {
  Types types;
  auto issues_of = [&](const std::string& text) { return Expression::parse(text).bind(types); };

  auto unknown = issues_of("resin_aded == false");
  REQUIRE(unknown.size() == 1);
  CHECK(unknown[0].column == 1);
  CHECK(unknown[0].message.find("unknown field 'resin_aded'") != std::string::npos);

  auto type = issues_of("resin_added == 3");
  REQUIRE(type.size() == 1);
  CHECK(type[0].column == 16);
  CHECK(type[0].message.find("expected a boolean") != std::string::npos);

  auto location = issues_of("resin_bottle.location == kitchen");
  REQUIRE(location.size() == 1);
  CHECK(location[0].column == 26);
  CHECK(location[0].message.find("\"kitchen\"") != std::string::npos);
  CHECK(location[0].message.find("storage_area") != std::string::npos);

  auto bounds = issues_of("layers_placed == 7");
  REQUIRE(bounds.size() == 1);
  CHECK(bounds[0].message.find("within [0.0, 4.0]") != std::string::npos);

  auto ordering = issues_of("note > 3");
  REQUIRE(ordering.size() == 1);
  CHECK(ordering[0].column == 1);

  auto truth = issues_of("layers_placed and resin_added");
  REQUIRE(truth.size() == 1);
  CHECK(truth[0].message.find("used as a condition") != std::string::npos);

  auto several = issues_of("resin_added == 1 or layers_placed == yes or nope");
  CHECK(several.size() == 3);
}

TEST_CASE("to_string renders a canonical form that parses back to the same meaning", "[task][expression]") {
  Expression e = bound("not (resin_added) and (layers_placed >= 2 or hardener_bottle.location in [workplace, human])");
  const std::string canonical = e.to_string();
  CHECK(canonical == "(not resin_added and (layers_placed >= 2 or hardener_bottle.location in [\"workplace\", \"human\"]))");
  Expression again = bound(canonical);
  CHECK(again.to_string() == canonical);
  CHECK(e.fields() == std::vector<std::string>{"hardener_bottle.location", "layers_placed", "resin_added"});
}

TEST_CASE("values format and compare across numeric types", "[task][expression]") {
  CHECK(format_value(Value(true)) == "true");
  CHECK(format_value(Value(std::int64_t{-3})) == "-3");
  CHECK(format_value(Value(0.5)) == "0.5");
  CHECK(format_value(Value(2.0)) == "2.0");
  CHECK(describe_value(Value(std::string("x"))) == "\"x\"");
  CHECK(values_equal(Value(std::int64_t{1}), Value(1.0)));
  CHECK_FALSE(values_equal(Value(std::string("1")), Value(std::int64_t{1})));
  CHECK(value_from_json(nlohmann::json(3)) == std::optional<Value>(std::int64_t{3}));
  CHECK_FALSE(value_from_json(nlohmann::json::array()).has_value());
  CHECK(to_json(Value(std::string("a"))) == nlohmann::json("a"));
}
