// RunOutputs: a process killed with SIGKILL mid-run leaves every line it wrote, each whole
// with its newline; JSON files are replaced whole.
#include <catch2/catch.hpp>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "aura/runtime/run_outputs.hpp"
#include "temp_dir.hpp"

using aura::runtime::RunOutputs;

namespace {

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("a SIGKILL loses no line written and leaves none cut", "[runtime][outputs]") {
  aura::test::TempDir dir;
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    RunOutputs outputs(dir.path(), std::chrono::hours(1));  // no sync: the kernel keeps it
    for (int i = 0; i < 500; ++i) {
      outputs.decision({{"cycle", i}, {"decision", "WAIT"}, {"trace", std::string(100, 'x')}});
      outputs.evidence({{"t", i * 0.1}, {"patch", {{"i", i}}}});
    }
    ::kill(::getpid(), SIGKILL);  // no destructor, no flush
    ::_exit(3);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);

  const std::string decisions = read(dir.path() / "decisions.jsonl");
  REQUIRE_FALSE(decisions.empty());
  CHECK(decisions.back() == '\n');
  std::istringstream lines(decisions);
  std::string text;
  int count = 0;
  while (std::getline(lines, text)) {
    const auto row = nlohmann::json::parse(text);
    CHECK(row.at("cycle") == count);
    ++count;
  }
  CHECK(count == 500);
  const std::string evidence = read(dir.path() / "evidence.jsonl");
  CHECK(std::count(evidence.begin(), evidence.end(), '\n') == 500);
}

TEST_CASE("a JSON file is replaced whole, never left half-written", "[runtime][outputs]") {
  aura::test::TempDir dir;
  RunOutputs outputs(dir.path());
  outputs.write_json("summary.json", {{"cycles", 1}});
  outputs.write_json("summary.json", {{"cycles", 2}});
  CHECK(nlohmann::json::parse(read(dir.path() / "summary.json")).at("cycles") == 2);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "summary.json.tmp"));
}

TEST_CASE("without a directory nothing is written", "[runtime][outputs]") {
  RunOutputs outputs(std::nullopt);
  outputs.decision({{"cycle", 0}});
  outputs.flush();
  CHECK_FALSE(outputs.dir().has_value());
}

TEST_CASE("evidence.jsonl stops at its cap and counts what it left out per source", "[runtime][outputs]") {
  aura::test::TempDir dir;
  std::uint64_t size = 0;
  {
    RunOutputs outputs(dir.path());
    outputs.set_evidence_max_bytes(4096);
    for (int i = 0; i < 200; ++i) {
      outputs.evidence({{"t", i * 0.1}, {"source", i % 4 == 0 ? "camera" : "imu"}, {"patch", {{"i", i}}}});
      outputs.decision({{"cycle", i}});  // the other files have no cap
    }
    size = outputs.evidence_bytes();
    CHECK(size <= 4096);
    CHECK(size > 4096 - 100);  // filled up to less than a row short
    const auto& dropped = outputs.evidence_not_logged();
    std::size_t lines = 0;
    std::istringstream log(read(dir.path() / "evidence.jsonl"));
    for (std::string line; std::getline(log, line);) ++lines;
    CHECK(lines + dropped.at("camera") + dropped.at("imu") == 200);
    CHECK(dropped.at("imu") > dropped.at("camera"));
  }
  CHECK(std::filesystem::file_size(dir.path() / "evidence.jsonl") == size);
  const std::string decisions = read(dir.path() / "decisions.jsonl");
  CHECK(std::count(decisions.begin(), decisions.end(), '\n') == 200);
}
