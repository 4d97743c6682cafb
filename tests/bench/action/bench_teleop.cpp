// Teleoperation's cost (docs/performance.md, "Teleoperation"):
//  - BM_TeleopControllerStep: one control period of the DLS controller on a moving arm
//    (clamp, workspace, Jacobian, DLS, limits), the work of every period while teleoperated;
//  - BM_TeleopInputToVelocityCommand: one input through the prog executor's C ABI as the
//    host sends it (maintain teleop_input on the plugin instance). The input's velocity
//    command goes out at the next control period, so the latency a user sees is this, plus
//    at most one period (8 ms on the twin, 1/rtde_frequency on a UR), plus one controller
//    step (BM_TeleopControllerStep).
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "aura/action/sim_robot.hpp"
#include "aura/action/teleop_control.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/instance.hpp"
#include "aura/plugin/library.hpp"

using namespace aura::action;

static void BM_TeleopControllerStep(benchmark::State& state) {
  SimConfig sim;
  SimulatedUr5 robot(sim, 0);
  TeleopController controller(TeleopLimits{}, sim.limits);
  Twist twist;
  twist << 0.05, 0.02, -0.01, 0.0, 0.0, 0.1;
  const std::int64_t period = sim.control_period_ns;
  std::int64_t t = 0;
  for (int i = 0; i < 50; ++i) {  // get the arm moving first
    controller.set_input({twist, true, t});
    const TeleopCommand c = controller.step(robot.state(), t, 0.008);
    if (c.kind == TeleopCommand::Kind::velocity) robot.speed_joints(c.velocity, c.acceleration);
    t += period;
    robot.sync(t);
  }
  const RobotState moving = robot.state();
  for (auto _ : state) {
    controller.set_input({twist, true, t});
    benchmark::DoNotOptimize(controller.step(moving, t, 0.008));
  }
}
BENCHMARK(BM_TeleopControllerStep);

// The host's path for one input (TeleopControl::input): the request JSON, the plugin
// instance's serialized maintain call through the C ABI, the executor's parse and its
// controller's input; wall clock host time (DefaultHostServices), so the twin steps the
// control periods that elapse, as live.
static void BM_TeleopInputToVelocityCommand(benchmark::State& state) {
  const std::string dir = AURA_SOURCE_DIR "/tests/fixtures/programs";
  const nlohmann::json task = {{"name", "bench"}, {"task_dir", dir}, {"skills", {{"skills", nlohmann::json::array()}}}};
  aura::plugin::DefaultHostServices services("{}", task.dump());
  aura::plugin::SkillExecutorInstance prog(
      aura::plugin::load_plugin_library(AURA_BINARY_DIR "/lib/aura/plugins/aura_prog.so", "prog"), "prog",
      {{"evidence_rate_hz", 0}, {"named_positions", "named_positions.json"}}, services);
  const std::uint64_t run = prog.start(R"({"skill": "operator:teleop", "teleop": true})");
  double vx = 0.05;
  for (auto _ : state) {
    vx = -vx;  // back and forth, so the arm stays in its box
    benchmark::DoNotOptimize(prog.maintain(
        {{"action", "teleop_input"}, {"run", run}, {"twist", {vx, 0.0, 0.0, 0.0, 0.0, 0.0}}, {"deadman", true}}));
  }
  prog.cancel(run);
}
BENCHMARK(BM_TeleopInputToVelocityCommand);
