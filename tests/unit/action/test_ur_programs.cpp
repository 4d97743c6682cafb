// Done-when of the UR backend: every skill program of every task in tasks/ runs end to end
// on UrBackend against the fake controller (one parameter combination per skill, the fake
// and the host clock both running time_scale times faster than the wall clock).
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "aura/action/interpreter.hpp"
#include "aura/action/ur_backend.hpp"
#include "fake_ur_controller.hpp"

using namespace aura::action;
namespace fs = std::filesystem;

namespace {

constexpr double kTimeScale = 500.0;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// Host time running kTimeScale times faster than the wall clock.
struct FastClock {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::int64_t now() const {
    const auto wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return static_cast<std::int64_t>(wall * kTimeScale * 1e9);
  }
};

// Candidate values of a parameter kind, in file order: scene objects/regions, else named positions.
std::vector<std::string> candidates(const std::string& kind, const nlohmann::json& scene, const NamedPositions& named) {
  std::vector<std::string> out;
  if (kind == "object" || kind == "region")
    for (const auto& e : scene.value(kind == "object" ? "objects" : "regions", nlohmann::json::array())) out.push_back(e.value("id", ""));
  else if (kind == "number")
    out = {"0.5"};
  else
    for (const auto& [name, _] : named.entries()) out.push_back(name);
  return out;
}

// The first combination of candidates that parses (positions exist for it).
std::optional<Program> first_runnable(const fs::path& file, std::map<std::string, std::string> fixed,
                                      const std::vector<std::pair<std::string, std::vector<std::string>>>& open,
                                      const NamedPositions& named, std::size_t k = 0) {
  if (k == open.size()) {
    ParseOptions o;
    o.positions = &named;
    o.parameters = fixed;
    auto r = load_program(file, o);
    return r.ok() ? std::move(r.program) : std::nullopt;
  }
  for (const auto& v : open[k].second) {
    fixed[open[k].first] = v;
    if (auto p = first_runnable(file, fixed, open, named, k + 1)) return p;
  }
  return std::nullopt;
}

}  // namespace

TEST_CASE("every skill program in tasks/ runs end to end on the UR backend against the fake controller") {
  const fs::path tasks = fs::path(AURA_SOURCE_DIR) / "tasks";
  if (!fs::exists(tasks)) return;
  aura::test::FakeUrOptions fo;
  fo.time_scale = kTimeScale;
  aura::test::FakeUrController fake(fo);
  FastClock clock;
  UrBackend robot(fake.backend_config(), clock.now());
  auto settle = [&](const std::function<bool()>& done) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!done() && std::chrono::steady_clock::now() < end) {
      robot.sync(clock.now());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return done();
  };
  REQUIRE(settle([&] { return robot.state().available; }));

  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(tasks))
    if (fs::exists(e.path() / "programs")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  std::set<std::string> ran_files;
  int runs = 0;
  for (const fs::path& dir : dirs) {
    const NamedPositions named = NamedPositions::load(dir / "named_positions.json");
    std::set<std::string> covered;  // programs that ran, directly or through a call
    const nlohmann::json scene = read_json(dir / "initial_scene.json");
    const nlohmann::json list = read_json(dir / "robot_skills.json").value("skills", nlohmann::json::array());
    for (const auto& listed : list) {
      nlohmann::json skill = listed;
      if (!skill.contains("program") && skill.contains("instance_of"))
        for (const auto& s : list)
          if (s.value("id", "") == skill["instance_of"]) {
            nlohmann::json merged = s;
            const nlohmann::json own = skill.value("parameters", nlohmann::json::object());
            for (const auto& [k, v] : own.items()) {
              merged["parameters"][k] = v;
              if (merged.contains("parameter_kinds")) merged["parameter_kinds"].erase(k);
            }
            skill = merged;
          }
      if (!skill.contains("program") || !skill["program"].is_string()) continue;
      const fs::path file = dir / skill["program"].get<std::string>();
      if (!ran_files.insert(file.lexically_normal().string() + skill.value("parameters", nlohmann::json::object()).dump()).second)
        continue;  // the same program with the same parameters ran already
      INFO("task " << dir.filename().string() << ", skill " << skill.value("id", "") << ": " << file.string());
      std::map<std::string, std::string> fixed = parameters_from_json(skill.value("parameters", nlohmann::json::object()));
      std::vector<std::pair<std::string, std::vector<std::string>>> open;
      const nlohmann::json kinds = skill.value("parameter_kinds", nlohmann::json::object());
      for (const auto& [k, kind] : kinds.items())
        if (!fixed.count(k)) open.emplace_back(k, candidates(kind.get<std::string>(), scene, named));
      auto program = first_runnable(file, fixed, open, named);
      REQUIRE(program);
      covered.insert(program->name);
      for (const Step& step : program->steps)
        if (const auto* call = std::get_if<EnterCall>(&step.operation)) covered.insert(call->program);
      // Host time runs kTimeScale times the wall here, so the wall time of socket round
      // trips (a gripper command) counts that many times against a motion's timeout.
      InterpreterOptions io;
      io.motion_timeout.margin_s = 5.0 * kTimeScale;
      Interpreter in(std::move(*program), robot, named, io);
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while (!is_terminal(in.state()) && std::chrono::steady_clock::now() < end) {
        in.advance_to(clock.now());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      INFO(in.message());
      REQUIRE(in.state() == RunState::succeeded);
      // The program's last arm position is where the controller is.
      CHECK((robot.state().joints - fake.joints()).cwiseAbs().maxCoeff() < 0.01);
      ++runs;
    }
    // Every program file of the task ran, as a skill's program or called by one.
    for (const auto& e : fs::directory_iterator(dir / "programs")) {
      if (e.path().extension() != ".prog") continue;
      INFO("task " << dir.filename().string() << ": " << e.path().filename().string() << " never ran");
      CHECK(covered.count(e.path().stem().string()) == 1);
    }
  }
  CHECK(runs >= 10);
  std::size_t motions = 0;
  for (const auto& s : fake.scripts()) motions += s.find("movej(") != std::string::npos || s.find("movel(") != std::string::npos;
  CHECK(motions > 0);
  WARN("task programs run on the UR backend: " << runs << ", motion scripts: " << motions);
}
