#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "aura/action/named_positions.hpp"

using namespace aura::action;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("aura_np_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<aura::Diagnostic> errors_of(const std::string& json) {
  try {
    (void)NamedPositions::from_json(nlohmann::json::parse(json), "np.json");
  } catch (const aura::DiagnosticError& e) {
    return e.diagnostics();
  }
  return {};
}

const char* kValid = R"({"positions": {
  "home": {"joints": [0, -1.57, 1.57, -1.57, -1.57, 0]},
  "pick": {"pose": {"position": [0.4, -0.3, 0.2], "orientation": [0, 1, 0, 0]},
           "joints": [0.1, -1.2, 1.5, -1.8, -1.57, 0.1], "x-note": "taught"}}})";

}  // namespace

TEST_CASE("named positions load joints and poses") {
  const NamedPositions p = NamedPositions::from_json(nlohmann::json::parse(kValid), "np.json");
  REQUIRE(p.contains("home"));
  CHECK((*p.find("home")->joints)[1] == Approx(-1.57));
  CHECK_FALSE(p.find("home")->pose);
  const NamedPosition* pick = p.find("pick");
  REQUIRE(pick->pose);
  CHECK(pick->pose->position.y() == Approx(-0.3));
  CHECK(pick->pose->orientation.x() == Approx(1.0));
  // pose_of falls back to FK of the joints.
  const Pose home = p.pose_of(*p.find("home"));
  CHECK((home.position - ur5::forward(*p.find("home")->joints).translation()).norm() < 1e-12);
  CHECK(p.find("nowhere") == nullptr);
}

TEST_CASE("named positions report every problem with its JSON pointer") {
  const auto d = errors_of(R"({"positions": {
    "a": {"joints": [0, 0, 0]},
    "b": {"pose": {"position": [0, 0, 0], "orientation": [1, 1, 0, 0]}},
    "c": {},
    "d": {"joints": [0, 0, 0, 0, 0, "x"]},
    "e": {"joints": [0, 0, 0, 0, 0, 0], "speed": 1},
    "f": {"joints": [0, 0, 0, 0, 0, 7]}}, "extra": 1})");
  REQUIRE(d.size() == 7);
  auto has = [&](const std::string& ptr, const std::string& text) {
    for (const auto& x : d)
      if (x.pointer == ptr && x.message.find(text) != std::string::npos && x.file == "np.json") return true;
    return false;
  };
  CHECK(has("/extra", "unknown field"));
  CHECK(has("/positions/a/joints", "expected an array of 6 numbers"));
  CHECK(has("/positions/b/pose/orientation", "unit quaternion"));
  CHECK(has("/positions/c", "needs \"joints\" or \"pose\""));
  CHECK(has("/positions/d/joints/5", "finite number"));
  CHECK(has("/positions/e/speed", "unknown field"));
  CHECK(has("/positions/f/joints", "limits"));
  CHECK(errors_of("[]").size() == 1);
  CHECK(errors_of(R"({"positions": 3})").front().pointer == "/positions");
}

TEST_CASE("loading a file with broken JSON names the file") {
  TempDir dir;
  write(dir.path / "np.json", "{\"positions\": {");
  try {
    (void)NamedPositions::load(dir.path / "np.json");
    FAIL("expected an error");
  } catch (const aura::DiagnosticError& e) {
    CHECK_THAT(e.what(), Catch::Contains("np.json") && Catch::Contains("invalid JSON"));
  }
  CHECK_THROWS_AS(NamedPositions::load(dir.path / "missing.json"), aura::DiagnosticError);
}

TEST_CASE("teach-in appends atomically and keeps the other entries") {
  TempDir dir;
  const fs::path file = dir.path / "named_positions.json";
  write(file, kValid);
  NamedPosition taught;
  taught.joints = (Joints() << 0.5, -1.0, 1.0, -1.5, -1.57, 0.2).finished();
  append_named_position(file, "taught_1", taught);
  const NamedPositions p = NamedPositions::load(file);
  CHECK(p.entries().size() == 3);
  CHECK((*p.find("taught_1")->joints)[0] == Approx(0.5));
  CHECK(p.find("pick")->pose);
  // The author's order is kept and the new entry comes last.
  const std::string text = read(file);
  CHECK(text.find("\"home\"") < text.find("\"pick\""));
  CHECK(text.find("\"pick\"") < text.find("\"taught_1\""));
  CHECK(text.find("x-note") != std::string::npos);
  CHECK_FALSE(fs::exists(file.string() + ".tmp"));
  // Replacing an entry.
  taught.joints = Joints::Zero();
  append_named_position(file, "taught_1", taught);
  CHECK(NamedPositions::load(file).find("taught_1")->joints->isZero());
  // A file that does not exist yet is created.
  NamedPosition pose_only;
  pose_only.pose = Pose{Eigen::Vector3d(0.3, 0.1, 0.2), Eigen::Quaterniond(0, 1, 0, 0)};
  append_named_position(dir.path / "new.json", "drop", pose_only);
  CHECK(NamedPositions::load(dir.path / "new.json").find("drop")->pose->position.x() == Approx(0.3));
}

TEST_CASE("a crash mid-write leaves the original intact") {
  TempDir dir;
  const fs::path file = dir.path / "named_positions.json";
  write(file, kValid);
  const std::string original = read(file);
  // A crash after the temp file was (partly) written but before the rename: the original is
  // what a reader sees, and the next teach-in replaces the stale temp file.
  write(file.string() + ".tmp", "{\"positions\": {\"home\": {\"joi");
  CHECK(read(file) == original);
  CHECK(NamedPositions::load(file).entries().size() == 2);
  NamedPosition taught;
  taught.joints = Joints::Constant(0.1);
  append_named_position(file, "after_crash", taught);
  CHECK(NamedPositions::load(file).entries().size() == 3);
  CHECK_FALSE(fs::exists(file.string() + ".tmp"));
}

TEST_CASE("teach-in refuses bad input without touching the file") {
  TempDir dir;
  const fs::path file = dir.path / "named_positions.json";
  write(file, kValid);
  const std::string original = read(file);
  NamedPosition bad;
  bad.joints = Joints::Constant(9.0);  // outside the limits
  CHECK_THROWS_AS(append_named_position(file, "bad", bad), aura::DiagnosticError);
  CHECK_THROWS_AS(append_named_position(file, "", bad), std::invalid_argument);
  CHECK_THROWS_AS(append_named_position(file, "empty", NamedPosition{}), std::invalid_argument);
  CHECK(read(file) == original);
  // A corrupt existing file is reported, not overwritten.
  write(file, "{broken");
  NamedPosition ok;
  ok.joints = Joints::Zero();
  CHECK_THROWS_AS(append_named_position(file, "x", ok), aura::DiagnosticError);
  CHECK(read(file) == "{broken");
}
