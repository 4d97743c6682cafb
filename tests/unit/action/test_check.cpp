#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "aura/action/check.hpp"

using aura::action::check_program;
namespace fs = std::filesystem;

namespace {

struct Task {
  fs::path dir;
  Task() {
    dir = fs::temp_directory_path() / ("aura_check_" + std::to_string(::getpid()));
    fs::create_directories(dir / "programs");
    write("named_positions.json", R"({"positions": {"home": {"joints": [0, -1.57, 1.57, -1.57, -1.57, 0]},
                                                    "pick": {"joints": [0.3, -1.3, 1.6, -1.9, -1.57, 0.3]}}})");
    write("robot_skills.json", R"({"skills": [
      {"id": "fixed", "executor": "prog", "program": "programs/fixed.prog", "parameters": {"where": "pick"}},
      {"id": "chosen", "executor": "prog", "program": "programs/chosen.prog", "parameter_kinds": {"where": "string"}}]})");
  }
  ~Task() { fs::remove_all(dir); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir / name) << text; }
};

}  // namespace

TEST_CASE("check_program uses the parameters of the skills that run the program") {
  Task t;
  t.write("programs/fixed.prog", "movej({where})\nmoverelative({where}, up, 0.05)\n");
  CHECK(check_program(t.dir, t.dir / "programs/fixed.prog").empty());
  t.write("programs/fixed.prog", "movej({where})\nmovej({other})\nset_speed(2)\n");
  const auto d = check_program(t.dir, t.dir / "programs/fixed.prog");
  REQUIRE(d.size() == 2);
  CHECK(d[0].line == 2);
  CHECK_THAT(d[0].message, Catch::Contains("missing parameter 'other'"));
  CHECK_THAT(d[1].to_string(), Catch::Contains("fixed.prog:3:11: found speed 2"));
}

TEST_CASE("check_program checks templates when parameters are chosen at run time or no skill runs it") {
  Task t;
  t.write("programs/chosen.prog", "movej({where})\nwait({t})\n");
  CHECK(check_program(t.dir, t.dir / "programs/chosen.prog").empty());
  t.write("programs/helper.prog", "movej(home)\nmovej(kitchen)\n");
  const auto d = check_program(t.dir, t.dir / "programs/helper.prog");
  REQUIRE(d.size() == 1);
  CHECK_THAT(d[0].message, Catch::Contains("unknown named position 'kitchen'"));
}

TEST_CASE("check_program reports a missing file or broken named positions") {
  Task t;
  CHECK_THAT(check_program(t.dir, t.dir / "programs/none.prog").at(0).message,
             Catch::Contains("no such file, expected a regular file"));
  t.write("named_positions.json", "{}");
  CHECK_THAT(check_program(t.dir, t.dir / "programs/none.prog").at(0).message, Catch::Contains("positions"));
}

TEST_CASE("every program in tasks/ passes check_program") {
  const fs::path tasks = fs::path(AURA_SOURCE_DIR) / "tasks";
  if (!fs::exists(tasks)) return;
  for (const auto& task : fs::directory_iterator(tasks)) {
    if (!fs::exists(task.path() / "programs")) continue;
    for (const auto& file : fs::directory_iterator(task.path() / "programs")) {
      if (file.path().extension() != ".prog") continue;
      const auto d = check_program(task.path(), file.path());
      for (const auto& x : d) UNSCOPED_INFO(x.to_string());
      CHECK(d.empty());
    }
  }
}
