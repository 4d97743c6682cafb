// Targets (issue #7): parse a 1,000-line program < 1 ms; analytic IK < 5 us; regularized
// IK < 50 us.
#include <benchmark/benchmark.h>

#include <random>

#include "aura/action/kinematics.hpp"
#include "aura/action/program.hpp"

using namespace aura::action;

namespace {

NamedPositions bench_positions() {
  return NamedPositions::from_json(nlohmann::json::parse(R"({"positions": {
    "home": {"joints": [0, -1.5708, 1.5708, -1.5708, -1.5708, 0]},
    "pick": {"joints": [-0.6, -1.3, 1.9, -2.17, -1.5708, -0.6]},
    "drop": {"pose": {"position": [-0.45, 0.1, 0.25], "orientation": [0, 0.7071068, 0.7071068, 0]}}}})"),
                                   "bench");
}

// 1,000 lines mixing every kind of instruction (moverelative excluded: it runs IK at parse
// time when the reference has joints; it is measured on its own below).
std::string thousand_lines() {
  const char* block[] = {
      "# pick from {src}",
      "set_speed(0.5)",
      "movej(home)",
      "movetojoint([0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0])",
      "movel([-0.45, -0.1, 0.3], [0.0, 0.7071068, 0.7071068, 0.0])",
      "if gripper_closed:",
      "  opengripper",
      "elif near(pick, 0.02):",
      "  gripper(0.3)",
      "else:",
      "  wait({t})",
      "end",
      "movej({src})",
      "closegripper",
      "compliant(on)",
      "movel(drop)",
      "compliant(off)",
      "",
      "wait(0.25)",
      "movej(home)",
  };
  std::string text;
  for (int i = 0; i < 50; ++i)
    for (const char* line : block) text += std::string(line) + "\n";
  return text;
}

void BM_Parse1000Lines(benchmark::State& state) {
  const NamedPositions positions = bench_positions();
  const std::string text = thousand_lines();
  ParseOptions options;
  options.positions = &positions;
  options.parameters = std::map<std::string, std::string>{{"src", "pick"}, {"t", "0.5"}};
  for (auto _ : state) {
    ParseResult r = parse_program(text, "bench.prog", options);
    if (!r.ok()) state.SkipWithError("parse failed");
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_Parse1000Lines)->Unit(benchmark::kMicrosecond);

std::vector<Eigen::Isometry3d> random_targets(int n) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i) {
    Joints q;
    for (int j = 0; j < 6; ++j) q[j] = angle(rng);
    out.push_back(ur5::forward(q));
  }
  return out;
}

void BM_AnalyticIk(benchmark::State& state) {
  const auto targets = random_targets(256);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ur5::analytic_ik(targets[i++ & 255]));
  }
}
BENCHMARK(BM_AnalyticIk)->Unit(benchmark::kNanosecond);

void BM_RegularizedIk(benchmark::State& state) {
  // moverelative's case: a 5-10 cm offset from a reference, seeded at the reference.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Joints q_ref = (Joints() << -0.6, -1.3, 1.9, -2.17, -1.5708, -0.6).finished();
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < 256; ++i) {
    Eigen::Isometry3d t = ur5::forward(q_ref);
    t.translation() += 0.1 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized() * (0.5 + 0.5 * std::abs(unit(rng)));
    targets.push_back(t);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ur5::regularized_ik(targets[i++ & 255], q_ref));
  }
}
BENCHMARK(BM_RegularizedIk)->Unit(benchmark::kMicrosecond);

void BM_ForwardKinematics(benchmark::State& state) {
  const Joints q = (Joints() << 0.1, -1.2, 1.4, -1.7, -1.57, 0.2).finished();
  for (auto _ : state) benchmark::DoNotOptimize(ur5::forward(q));
}
BENCHMARK(BM_ForwardKinematics)->Unit(benchmark::kNanosecond);

}  // namespace
