// aura::json::read_text_file: only regular files, of a bounded size, are read; a FIFO does
// not block, a link to /dev/zero does not read gigabytes, and each error says what the
// path is.
#include <catch2/catch.hpp>

#include <fstream>
#include <sys/stat.h>

#include "aura/json/text_file.hpp"
#include "temp_dir.hpp"

using aura::Diagnostic;
using aura::json::read_text_file;

namespace {

std::string error_of(const std::filesystem::path& path, std::size_t max_bytes = aura::json::kMaxInputFileBytes) {
  std::vector<Diagnostic> out;
  CHECK_FALSE(read_text_file(path, out, max_bytes).has_value());
  REQUIRE(out.size() == 1);
  CHECK(out[0].file == path.string());
  return out[0].message;
}

}  // namespace

TEST_CASE("a regular file, or a link to one, is read whole", "[json][file]") {
  aura::test::TempDir dir;
  std::ofstream(dir.path() / "a.json", std::ios::binary) << std::string("{\"a\": 1}\n\0x", 11);
  std::filesystem::create_symlink(dir.path() / "a.json", dir.path() / "link.json");
  std::vector<Diagnostic> out;
  const auto text = read_text_file(dir.path() / "link.json", out);
  REQUIRE(text.has_value());
  CHECK(*text == std::string("{\"a\": 1}\n\0x", 11));
  CHECK(out.empty());
}

TEST_CASE("what is not a regular file is named, and nothing blocks", "[json][file]") {
  aura::test::TempDir dir;
  CHECK(error_of(dir.path() / "missing.json") == "no such file, expected a regular file");
  CHECK(error_of(dir.path()) == "a directory, expected a regular file");
  REQUIRE(::mkfifo((dir.path() / "fifo.prog").c_str(), 0600) == 0);
  CHECK(error_of(dir.path() / "fifo.prog") == "a FIFO, expected a regular file");  // returns at once
  std::filesystem::create_symlink("/dev/zero", dir.path() / "zero.json");
  CHECK(error_of(dir.path() / "zero.json") == "a character device, expected a regular file");
}

TEST_CASE("a file over the size limit is refused before it is read", "[json][file]") {
  aura::test::TempDir dir;
  std::ofstream(dir.path() / "big.csv") << std::string(2000, 'x');
  CHECK(error_of(dir.path() / "big.csv", 1000) == "2000 bytes, more than the limit of 1000 bytes");
  std::vector<Diagnostic> out;
  CHECK(read_text_file(dir.path() / "big.csv", out, 2000).value().size() == 2000);
}

TEST_CASE("reading: the throwing form carries the same diagnostic", "[json][file]") {
  aura::test::TempDir dir;
  try {
    (void)aura::json::read_text_file_or_throw(dir.path() / "none.prog");
    FAIL("no error");
  } catch (const aura::DiagnosticError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(std::string(e.what()) == (dir.path() / "none.prog").string() + ": no such file, expected a regular file");
  }
}
