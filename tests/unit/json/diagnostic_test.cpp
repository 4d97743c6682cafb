// DiagnosticError keeps a report of a sane size: at most kMaxDiagnostics entries and one
// saying how many more, each message cut on a UTF-8 boundary saying how long it was.
#include <catch2/catch.hpp>

#include <algorithm>

#include "aura/json/diagnostic.hpp"

using aura::Diagnostic;
using aura::DiagnosticError;

TEST_CASE("a report of many problems keeps the first ones and says how many more", "[json][diagnostic]") {
  std::vector<Diagnostic> many;
  for (int i = 0; i < 250; ++i) many.push_back({"dag.json", "/nodes/" + std::to_string(i), 0, 0, "found x"});
  const DiagnosticError error(many);
  REQUIRE(error.diagnostics().size() == 101);
  CHECK(error.diagnostics()[99].pointer == "/nodes/99");
  CHECK(error.diagnostics().back().to_string() == "dag.json: ... and 150 more problems (the first 100 are shown)");
  const std::string what = error.what();
  CHECK(std::count(what.begin(), what.end(), '\n') == 100);
}

TEST_CASE("a huge message is cut on a UTF-8 boundary, saying how long it was", "[json][diagnostic]") {
  std::string text = "in \"";
  for (int i = 0; i < 1000; ++i) text += "\xC3\xA9";  // é, two bytes each
  text += "\"";
  const DiagnosticError error({{"p.json", "/x", 0, 0, text}});
  const std::string& message = error.diagnostics().at(0).message;
  CHECK(message.size() < 1040);
  CHECK(message.find("... (2005 characters in all)") != std::string::npos);
  const std::string kept = message.substr(0, message.find("..."));
  CHECK(kept.size() % 2 == 0);  // "in \"" is 4 bytes, then whole é's only
}

TEST_CASE("a small report is kept whole", "[json][diagnostic]") {
  const DiagnosticError error({{"a.json", "", 1, 2, "found y, expected z"}});
  REQUIRE(error.diagnostics().size() == 1);
  CHECK(std::string(error.what()) == "a.json:1:2: found y, expected z");
}
