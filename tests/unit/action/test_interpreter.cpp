#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "aura/action/interpreter.hpp"
#include "aura/action/sim_robot.hpp"

using namespace aura::action;
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;
const fs::path kFixtures = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/programs";

const NamedPositions& positions() {
  static const NamedPositions p = NamedPositions::load(kFixtures / "named_positions.json");
  return p;
}

Program compile(const std::string& text, std::map<std::string, std::string> parameters = {},
                const NamedPositions& named = positions()) {
  ParseOptions o;
  o.positions = &named;
  o.parameters = std::move(parameters);
  ParseResult r = parse_program(text, (kFixtures / "inline.prog").string(), o);
  for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
  REQUIRE(r.ok());
  return std::move(*r.program);
}

// Runs until the program ends (or `limit`), in 100 ms host steps.
void run_to_end(Interpreter& in, std::int64_t& now, std::int64_t limit = 120 * kS) {
  while (!is_terminal(in.state()) && now < limit) {
    now += 100 * kMs;
    in.advance_to(now);
  }
}

const char* kLongMove =
    "movej(home)\n"
    "movetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])\n"
    "wait(1.0)\n"
    "movej(home)\n";

}  // namespace

TEST_CASE("a program runs to completion and logs every instruction") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile("set_speed(0.8)\nmovej(above_table)\nclosegripper\nwait(0.5)\nif gripper_closed:\n"
                         "  opengripper\nelse:\n  stop\nend\nmovej(home)\n"),
                 sim, positions());
  std::vector<ProgramEvent> streamed;
  in.set_event_sink([&](const ProgramEvent& e) { streamed.push_back(e); });
  std::int64_t now = 0;
  double last_progress = 0.0;
  while (!is_terminal(in.state())) {
    now += 50 * kMs;
    in.advance_to(now);
    REQUIRE(in.progress() >= last_progress);
    last_progress = in.progress();
    REQUIRE(now < 60 * kS);
  }
  CHECK(in.state() == RunState::succeeded);
  CHECK(in.progress() == 1.0);
  CHECK(sim.state().gripper == 0.0);
  CHECK((sim.state().joints - *positions().find("home")->joints).norm() < 1e-12);
  const auto& ev = in.events();
  REQUIRE(ev.size() == 7);  // else: and stop are skipped
  CHECK(streamed.size() == ev.size());
  CHECK(ev[1].instruction == "movej(above_table)");
  CHECK(ev[1].line == 2);
  CHECK(ev[1].result == "ok");
  CHECK(ev[1].end_s > ev[1].start_s);
  CHECK(ev[2].end_s - ev[2].start_s == Approx(0.704).margin(0.009));  // closing time
  CHECK(ev[3].end_s - ev[3].start_s == Approx(0.5).margin(0.0081));     // wait, in whole periods
  CHECK(ev[4].instruction == "if gripper_closed:");
  CHECK(ev[4].result == "true");
  for (std::size_t i = 1; i < ev.size(); ++i) CHECK(ev[i].start_s == Approx(ev[i - 1].end_s));
}

TEST_CASE("the fixture programs run on the twin, calls and parameters included") {
  ParseOptions o;
  o.positions = &positions();
  o.parameters = std::map<std::string, std::string>{{"source", "storage_pick"}, {"destination", "workplace_drop"}, {"lift", "0.08"}};
  for (const char* name : {"pick_and_place.prog", "inspect_and_consolidate.prog"}) {
    ParseResult r = load_program(kFixtures / name, o);
    for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
    REQUIRE(r.ok());
    SimulatedUr5 sim(SimConfig{}, 0);
    Interpreter in(std::move(*r.program), sim, positions());
    std::int64_t now = 0;
    run_to_end(in, now);
    INFO(name << ": " << in.message());
    CHECK(in.state() == RunState::succeeded);
  }
}

TEST_CASE("moverelative lands at the reference offset, on the reference's branch") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile("movej(home)\nmoverelative(storage_pick, up, 0.1)\n"), sim, positions());
  std::int64_t now = 0;
  run_to_end(in, now);
  REQUIRE(in.state() == RunState::succeeded);
  const Joints ref = *positions().find("storage_pick")->joints;
  const Eigen::Isometry3d at = ur5::forward(sim.state().joints);
  const Eigen::Isometry3d want = ur5::forward(ref);
  CHECK((at.translation() - want.translation() - Eigen::Vector3d(0, 0, 0.1)).norm() < 1e-6);
  CHECK(ur5::pose_error(at, want).tail<3>().norm() < 1e-6);
  CHECK(ur5::branch_of(sim.state().joints) == ur5::branch_of(ref));
  CHECK((sim.state().joints - ref).cwiseAbs().maxCoeff() < 0.5);
}

TEST_CASE("motions suspend and restore compliant mode") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile("compliant(on)\nmovej(above_table)\nwait(1)\ncompliant(off)\n"), sim, positions());
  std::int64_t now = 0;
  in.advance_to(now += 500 * kMs);
  CHECK(sim.state().moving);
  CHECK_FALSE(sim.state().compliant);  // suspended during the motion
  while (sim.state().moving) in.advance_to(now += 8 * kMs);
  in.advance_to(now += 8 * kMs);
  CHECK(sim.state().compliant);  // restored after it
  run_to_end(in, now);
  CHECK(in.state() == RunState::succeeded);
  CHECK_FALSE(sim.state().compliant);
}

TEST_CASE("pause holds the program and the arm; resume finishes it later") {
  auto finish_time = [](bool with_pause) {
    SimulatedUr5 sim(SimConfig{}, 0);
    Interpreter in(compile(kLongMove), sim, positions());
    std::int64_t now = 0;
    in.advance_to(now = 1 * kS);  // mid-way through the second move
    if (with_pause) {
      REQUIRE(sim.state().moving);
      in.pause();
      CHECK(in.state() == RunState::paused);
      in.advance_to(now = 5 * kS);
      const Joints held = sim.state().joints;
      CHECK(sim.state().velocities.isZero());
      in.advance_to(now = 7 * kS);
      CHECK(sim.state().joints == held);
      CHECK(in.state() == RunState::paused);
      in.resume();
    }
    while (!is_terminal(in.state())) in.advance_to(now += 8 * kMs);
    CHECK(in.state() == RunState::succeeded);
    return now;
  };
  const std::int64_t plain = finish_time(false), paused = finish_time(true);
  CHECK(paused > plain + 5 * kS);  // paused for 6 s; braking and re-accelerating overlap it
  CHECK(paused < plain + 7 * kS);
}

TEST_CASE("a wait freezes while paused") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile("wait(1.0)\n"), sim, positions());
  in.advance_to(400 * kMs);
  in.pause();
  in.advance_to(2 * kS);
  CHECK(in.state() == RunState::paused);
  in.resume();
  in.advance_to(2 * kS + 592 * kMs);
  CHECK(in.state() == RunState::running);
  in.advance_to(2 * kS + 608 * kMs);
  CHECK(in.state() == RunState::succeeded);
}

TEST_CASE("stop ends the run and halts the arm") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile(kLongMove), sim, positions());
  in.advance_to(1 * kS);
  REQUIRE(sim.state().moving);
  in.stop();
  CHECK(in.state() == RunState::stopped);
  in.advance_to(1 * kS + 8 * kMs);
  CHECK(sim.state().velocities.isZero());
  CHECK(in.events().back().result == "stopped");
  in.advance_to(10 * kS);
  CHECK(in.state() == RunState::stopped);
}

TEST_CASE("a safety interrupt mid-motion stops the arm within one control period") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile(kLongMove), sim, positions());
  in.advance_to(1 * kS);
  REQUIRE(sim.state().velocities.cwiseAbs().maxCoeff() > 0.5);
  const Joints at_interrupt = sim.state().joints;
  in.safety_interrupt("person in the cell");
  CHECK(in.state() == RunState::interrupted);
  CHECK_THAT(in.message(), Catch::Contains("person in the cell"));
  in.advance_to(1 * kS + 8 * kMs);  // one control period later
  CHECK(sim.state().velocities.isZero());
  CHECK(sim.state().joints == at_interrupt);
  CHECK_THAT(in.events().back().result, Catch::StartsWith("interrupted"));
  CHECK(in.events().back().line == 2);
}

TEST_CASE("a safety interrupt between motions keeps the next motion from starting") {
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile(kLongMove), sim, positions());
  std::int64_t now = 0;
  while (in.current_step() && in.current_step()->line != 3) in.advance_to(now += 8 * kMs);
  in.advance_to(now += 100 * kMs);  // inside wait(1.0)
  CHECK_FALSE(sim.state().moving);
  in.safety_interrupt("e-stop");
  in.advance_to(now += 5 * kS);
  CHECK(in.state() == RunState::interrupted);
  CHECK_FALSE(sim.state().moving);
  CHECK(sim.state().velocities.isZero());
  CHECK(in.events().back().line == 3);
}

TEST_CASE("a failing instruction fails the run with file:line and the reason") {
  NamedPositions named = positions();
  NamedPosition unreachable;
  unreachable.pose = Pose{Eigen::Vector3d(1.5, 0.0, 0.3), Eigen::Quaterniond(0, 1, 0, 0)};
  named.set("too_far", unreachable);
  SimulatedUr5 sim(SimConfig{}, 0);
  Interpreter in(compile("movej(home)\nmovej(too_far)\nopengripper\n", {}, named), sim, named);
  std::int64_t now = 0;
  run_to_end(in, now);
  CHECK(in.state() == RunState::failed);
  CHECK_THAT(in.message(), Catch::Contains("inline.prog:2: movej(too_far): no IK solution"));
  CHECK(in.events().back().line == 2);
}

TEST_CASE("speed scale slows every motion") {
  auto duration = [](double scale) {
    SimulatedUr5 sim(SimConfig{}, 0);
    InterpreterOptions o;
    o.speed_scale = scale;
    Interpreter in(compile("movetojoint([1.5, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])\n"), sim, positions(), o);
    std::int64_t now = 0;
    while (!is_terminal(in.state())) in.advance_to(now += 8 * kMs);
    return now;
  };
  CHECK(duration(0.5) > duration(1.0) + 1 * kS);
}

// ---------------------------------------------------------------- task programs

namespace {

// Candidate values for a skill's parameter_kinds: objects and regions of the scene, named
// positions for strings, a mid value for numbers.
std::vector<std::string> candidates(const std::string& kind, const nlohmann::json& scene, const NamedPositions& named) {
  std::vector<std::string> out;
  if (kind == "object" || kind == "region")
    for (const auto& e : scene.value(kind == "object" ? "objects" : "regions", nlohmann::json::array()))
      out.push_back(e.value("id", ""));
  else if (kind == "number")
    out = {"0.5"};
  else
    for (const auto& [name, _] : named.entries()) out.push_back(name);
  return out;
}

// Every combination of the candidates (bounded).
std::vector<std::map<std::string, std::string>> combinations(const std::map<std::string, std::vector<std::string>>& options) {
  std::vector<std::map<std::string, std::string>> out{{}};
  for (const auto& [key, values] : options) {
    std::vector<std::map<std::string, std::string>> next;
    for (const auto& partial : out)
      for (const auto& v : values) {
        if (next.size() >= 400) break;
        auto m = partial;
        m[key] = v;
        next.push_back(std::move(m));
      }
    out = std::move(next);
  }
  return out;
}

bool only_unknown_names(const std::vector<aura::Diagnostic>& diagnostics) {
  for (const auto& d : diagnostics)
    if (d.message.find("unknown named position") == std::string::npos && d.message.find("called here") == std::string::npos)
      return false;
  return true;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

}  // namespace

TEST_CASE("every program in tasks/ parses and runs to completion on the twin") {
  const fs::path tasks = fs::path(AURA_SOURCE_DIR) / "tasks";
  if (!fs::exists(tasks)) return;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(tasks))
    if (fs::exists(e.path() / "programs")) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  int runs = 0;
  for (const fs::path& dir : dirs) {
    INFO("task " << dir.filename().string());
    const NamedPositions named = NamedPositions::load(dir / "named_positions.json");
    const nlohmann::json skills = read_json(dir / "robot_skills.json");
    const nlohmann::json scene = read_json(dir / "initial_scene.json");
    std::set<std::string> invoked;
    const nlohmann::json list = skills.value("skills", nlohmann::json::array());
    auto base_of = [&](const nlohmann::json& skill) {
      // An "instance_of" skill runs its base skill's program with its own parameters.
      if (skill.contains("program") || !skill.contains("instance_of")) return skill;
      for (const auto& s : list)
        if (s.value("id", "") == skill["instance_of"]) {
          nlohmann::json merged = s;
          const nlohmann::json own = skill.value("parameters", nlohmann::json::object());
          for (const auto& [k, v] : own.items()) {
            merged["parameters"][k] = v;
            if (merged.contains("parameter_kinds") && merged["parameter_kinds"].is_object()) merged["parameter_kinds"].erase(k);
          }
          return merged;
        }
      return skill;
    };
    for (const auto& listed : list) {
      const nlohmann::json skill = base_of(listed);
      if (!skill.contains("program") || !skill["program"].is_string()) continue;
      const fs::path file = dir / skill["program"].get<std::string>();
      invoked.insert(file.lexically_normal().string());
      INFO("skill " << skill.value("id", "") << " runs " << file.string());
      // The skill's own parameters, and for parameter_kinds every candidate value.
      std::map<std::string, std::vector<std::string>> options;
      for (const auto& [k, v] : parameters_from_json(skill.value("parameters", nlohmann::json::object()))) options[k] = {v};
      const nlohmann::json kinds = skill.value("parameter_kinds", nlohmann::json::object());
      for (const auto& [k, kind] : kinds.items())
        if (!options.count(k)) options[k] = candidates(kind.get<std::string>(), scene, named);
      int ran_this = 0;
      for (const auto& parameters : combinations(options)) {
        ParseOptions o;
        o.positions = &named;
        o.parameters = parameters;
        ParseResult r = load_program(file, o);
        if (!r.ok()) {
          // A combination naming positions the task does not have (item x destination) is
          // not a program error; anything else is.
          for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
          REQUIRE(only_unknown_names(r.diagnostics));
          continue;
        }
        SimulatedUr5 sim(SimConfig{}, 0);
        Interpreter in(std::move(*r.program), sim, named);
        std::int64_t now = 0;
        run_to_end(in, now, 600 * kS);
        INFO(in.message());
        REQUIRE(in.state() == RunState::succeeded);
        ++ran_this;
      }
      CHECK(ran_this > 0);
      runs += ran_this;
    }
    // Programs no skill runs directly (sub-programs) must pass the template check.
    for (const auto& e : fs::directory_iterator(dir / "programs")) {
      if (e.path().extension() != ".prog" || invoked.count(e.path().lexically_normal().string())) continue;
      ParseOptions o;
      o.positions = &named;
      o.parameters = std::nullopt;
      const ParseResult r = load_program(e.path(), o);
      for (const auto& d : r.diagnostics) UNSCOPED_INFO(d.to_string());
      CHECK(r.diagnostics.empty());
    }
  }
  WARN("task program runs on the twin: " << runs);
}
