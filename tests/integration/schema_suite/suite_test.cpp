// The official JSON Schema Test Suite (Debian json-schema-test-suite, draft 7: the newest
// draft it ships; aura/json/schema.hpp implements a subset of draft 2020-12) against
// aura::json::Schema. Every case either passes or is on skips.txt with a reason, and every
// case on skips.txt still does not pass, so the list stays true in both directions.
//
// skips.txt lines: "<file> | <group description> | <case description> | <reason>". A
// group or case of "*" covers every group of the file or case of the group; such a wide
// entry is allowed only where the schema is refused at compile (then no case can pass).
// AURA_SCHEMA_SUITE_PRINT=1 prints an entry for every unlisted failure, to start from.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "aura/json/schema.hpp"

namespace fs = std::filesystem;
using aura::json::Schema;
using nlohmann::json;

namespace {

const fs::path kSuite = AURA_JSON_SCHEMA_SUITE_DIR;
const fs::path kSkips = fs::path(AURA_SOURCE_DIR) / "tests" / "integration" / "schema_suite" / "skips.txt";

struct Key {
  std::string file, group, test;
  auto operator<=>(const Key&) const = default;
};

struct Skip {
  Key key;
  std::string reason;
  int line = 0;
  bool used = false;
};

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(' ');
  const auto e = s.find_last_not_of(' ');
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<Skip> read_skips() {
  std::ifstream in(kSkips);
  if (!in) throw std::runtime_error("cannot read " + kSkips.string());
  std::vector<Skip> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (trim(line).empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    for (std::size_t at = 0;;) {
      const auto bar = line.find(" | ", at);
      fields.push_back(trim(line.substr(at, bar == std::string::npos ? std::string::npos : bar - at)));
      if (bar == std::string::npos) break;
      at = bar + 3;
    }
    if (fields.size() != 4 || fields[3].empty()) {
      throw std::runtime_error(kSkips.string() + ":" + std::to_string(n) +
                               ": expected \"file | group | case | reason\" with a reason");
    }
    out.push_back(Skip{{fields[0], fields[1], fields[2]}, fields[3], n});
  }
  return out;
}

// The suite's files for the draft, optional/ included, as paths relative to kSuite.
std::vector<std::string> suite_files() {
  std::vector<std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(kSuite)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      out.push_back(fs::relative(entry.path(), kSuite).generic_string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

struct Outcome {
  std::size_t cases = 0, passed = 0, skipped = 0, refused_cases = 0, refused_groups = 0;
  std::vector<std::string> problems;
  std::vector<std::string> unlisted;  // suggested skips.txt lines
};

class Run {
 public:
  explicit Run(std::vector<Skip>& skips) : skips_(skips) {}

  void file(const std::string& name) {
    const json groups = read_json(kSuite / name);
    for (const json& group : groups) this->group(name, group);
  }

  Outcome& outcome() { return out_; }

 private:
  // The entry covering a case: exact first, then the group's "*", then the file's "*".
  Skip* find(const Key& key) {
    for (const Key& k : {key, Key{key.file, key.group, "*"}, Key{key.file, "*", "*"}}) {
      for (Skip& s : skips_) {
        if (s.key == k) return &s;
      }
    }
    return nullptr;
  }

  void group(const std::string& file, const json& group) {
    const std::string description = group.at("description").get<std::string>();
    std::optional<Schema> schema;
    std::string refusal;
    try {
      schema.emplace(Schema::compile(group.at("schema")));
    } catch (const std::invalid_argument& e) {
      refusal = e.what();
      ++out_.refused_groups;
      // A refusal names the schema pointer and what is wrong there.
      static const std::regex kShape(R"(^schema (\(root\)|(/[^ ]*)+): .+)");
      if (!std::regex_match(refusal, kShape)) out_.problems.push_back(file + ": refusal without a pointer: " + refusal);
    }
    for (const json& test : group.at("tests")) {
      const Key key{file, description, test.at("description").get<std::string>()};
      ++out_.cases;
      std::string failure;
      if (!schema) {
        failure = "refused at compile: " + refusal;
      } else if (schema->validate(test.at("data")).empty() != test.at("valid").get<bool>()) {
        failure = test.at("valid").get<bool>() ? "valid in the suite, refused here" : "invalid in the suite, accepted here";
      }
      judge(key, failure, !schema);
    }
  }

  void judge(const Key& key, const std::string& failure, bool refused) {
    const std::string where = key.file + " | " + key.group + " | " + key.test;
    Skip* skip = find(key);
    if (skip) skip->used = true;
    if (failure.empty()) {
      ++out_.passed;
      if (skip) out_.problems.push_back(where + ": passes but is listed as skipped (skips.txt:" + std::to_string(skip->line) + ")");
      return;
    }
    if (!skip) {
      out_.problems.push_back(where + ": " + failure);
      out_.unlisted.push_back(where + " | " + failure);
      return;
    }
    if (skip->key.test == "*" && !refused) {
      out_.problems.push_back(where + ": fails without a refusal at compile, but skips.txt:" + std::to_string(skip->line) +
                              " covers it with \"*\" (list the case itself)");
    }
    ++out_.skipped;
    if (refused) ++out_.refused_cases;
  }

  std::vector<Skip>& skips_;
  Outcome out_;
};

}  // namespace

TEST_CASE("schema suite: every draft-7 case passes or is listed in skips.txt, and every listed case fails") {
  if (!fs::is_directory(kSuite)) FAIL(kSuite.string() + " is missing: install json-schema-test-suite (scripts/setup.sh)");
  std::vector<Skip> skips = read_skips();
  Run run(skips);
  const auto files = suite_files();
  REQUIRE(files.size() > 30);
  for (const auto& name : files) run.file(name);
  Outcome& out = run.outcome();
  for (const Skip& s : skips) {
    if (!s.used) out.problems.push_back("skips.txt:" + std::to_string(s.line) + ": names no case of the suite");
  }
  std::cout << "JSON Schema Test Suite (" << kSuite.string() << "): " << out.cases << " cases, " << out.passed
            << " pass, " << out.skipped << " skipped (" << out.refused_cases << " in " << out.refused_groups
            << " schemas refused at compile, " << out.skipped - out.refused_cases << " wrong results listed)\n";
  if (std::getenv("AURA_SCHEMA_SUITE_PRINT")) {
    for (const auto& line : out.unlisted) std::cout << line << "\n";
  }
  for (const auto& p : out.problems) UNSCOPED_INFO(p);
  CHECK(out.problems.empty());
  CHECK(out.passed + out.skipped == out.cases);
}
