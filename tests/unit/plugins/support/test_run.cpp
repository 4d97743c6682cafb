// The run's facts and the output log of plugins/support.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "auraplug/support/output_log.hpp"
#include "auraplug/support/run.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using aura::support::OutputLog;
using nlohmann::json;

namespace {

std::string read(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("the output file is under the run's output folder, when there is one and a name", "[plugins][support][run]") {
  const json run = {{"output_dir", "/tmp/out"}};
  CHECK(aura::support::output_file(run, "intent.jsonl") == fs::path("/tmp/out/intent.jsonl"));
  CHECK_FALSE(aura::support::output_file(run, ""));
  CHECK_FALSE(aura::support::output_file(json::object(), "intent.jsonl"));
  CHECK_FALSE(aura::support::output_file(json{{"output_dir", 3}}, "intent.jsonl"));
}

TEST_CASE("the task folder is the run's, else the fallback", "[plugins][support][run]") {
  CHECK(aura::support::run_task_dir(json{{"task_dir", "/t"}}, "/f") == "/t");
  CHECK(aura::support::run_task_dir(json::object(), "/f") == "/f");
  CHECK(aura::support::run_task_dir(json{{"task_dir", nullptr}}, "/f") == "/f");
}

TEST_CASE("the source folder is an episode folder, or a file's folder", "[plugins][support][run]") {
  const aura::test::TempDir dir;
  CHECK(aura::support::source_dir(json{{"source", {{"location", dir.path().string()}}}}) == dir.path());
  CHECK(aura::support::source_dir(json{{"source", {{"location", (dir.path() / "video.mp4").string()}}}}) == dir.path());
  CHECK(aura::support::source_dir(json{{"source", "twin"}}).empty());
  CHECK(aura::support::source_dir(json::object()).empty());
}

TEST_CASE("annotations come from the source, or a file relative to the task", "[plugins][support][run]") {
  const json run = {{"source", {{"kind", "episode"}, {"location", "/e"}, {"annotations", "/e/annotations.json"}}}};
  CHECK(aura::support::resolve_annotations("source", run, "/t", "replay") == fs::path("/e/annotations.json"));
  CHECK(aura::support::resolve_annotations("gt.json", run, "/t", "replay") == fs::path("/t/gt.json"));
  CHECK_FALSE(aura::support::resolve_annotations("source", json::object(), "/t", "replay"));  // --check
  const json bare = {{"source", {{"kind", "episode"}, {"location", "/e"}}}};
  CHECK_THROWS_AS(aura::support::resolve_annotations("source", bare, "/t", "replay"), std::invalid_argument);
}

TEST_CASE("the output log is truncated in open, one flushed line a record, quiet when closed",
          "[plugins][support][output_log]") {
  const aura::test::TempDir dir;
  const fs::path file = dir.path() / "run" / "intent.jsonl";
  {
    std::ofstream old((fs::create_directories(file.parent_path()), file));
    old << "from an earlier run\n";
  }
  OutputLog log(file, "intent");
  log.write(json{{"before", "open"}});  // closed: nothing
  log.open();
  CHECK(log.is_open());
  CHECK(read(file).empty());
  log.write(json{{"t", 1}});
  CHECK(read(file) == "{\"t\":1}\n");  // flushed before close
  log.close();
  log.write(json{{"t", 2}});
  CHECK_FALSE(log.is_open());
  CHECK(read(file) == "{\"t\":1}\n");
}

TEST_CASE("an output log without a path does nothing", "[plugins][support][output_log]") {
  OutputLog log(std::nullopt, "intent");
  log.open();
  CHECK_FALSE(log.is_open());
  log.write(json{{"t", 1}});
}

TEST_CASE("an output log that cannot be written is an error naming the plugin and file",
          "[plugins][support][output_log]") {
  const aura::test::TempDir dir;
  std::ofstream(dir.path() / "file") << "x";
  OutputLog log(dir.path() / "file" / "intent.jsonl", "intent");  // a folder under a file
  try {
    log.open();
    FAIL("no error");
  } catch (const aura::sdk::Error& e) {
    CHECK(e.status() == AURA_ERROR);
    CHECK(std::string(e.what()) == "intent: cannot write " + (dir.path() / "file" / "intent.jsonl").string());
  }
}
