// Property: the final snapshot and digest depend only on the evidence, never on which
// thread submitted what when. Thousands of random patch sequences (valid and invalid
// writes, step regressions, ties in time, partial patches, events, relations, extensions)
// are folded three ways -- in generation order, in a random cross-source order, and from
// several threads racing -- and must agree cycle by cycle.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <thread>

#include <spdlog/spdlog.h>

#include "aura/world/world_model.hpp"
#include "hand_layup_fixture.hpp"

using namespace aura::world;
using aura::world::testing::hand_layup_spec;
using nlohmann::json;

namespace {

using Rng = std::mt19937_64;

template <typename T>
const T& pick(Rng& rng, const std::vector<T>& items) {
  return items[std::uniform_int_distribution<std::size_t>(0, items.size() - 1)(rng)];
}

bool chance(Rng& rng, double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }

json random_patch(Rng& rng) {
  static const std::vector<std::pair<std::string, std::vector<json>>> state = {
      {"resin_added", {true, false, "yes", "unknown"}},
      {"layers_placed", {0, 1, 2, 3, 4, 5, 2.5}},
      {"current_phase", {"resin_preparation", "layup", "cleanup", "lay_up"}},
      {"current_action", {"", "pour", "mix", 3}},
      {"predicted_next_action_confidence", {0.1, 0.9, 1.5}},
      {"mixture_weight_g", {12.5, 100, -1}},
      {"not_a_variable", {true}}};
  static const std::vector<std::string> objects = {"resin_bottle", "hardener_bottle", "roller", "brush_2",
                                                   "glue_gun"};
  static const std::vector<json> locations = {"storage_area", "workplace", "human", "robot", "unknown", "kitchen", 7};
  static const std::vector<std::string> steps = {"add_resin", "mix", "place_sheet_1", "task_complete", "nope"};
  static const std::vector<json> statuses = {"pending", "in_progress", "completed", "completed", "done"};
  static const std::vector<json> robot = {"idle", "busy", "error", "sleeping"};
  static const std::vector<RelationSpec> relations = {{"resin_bottle", "on", "workplace"},
                                                      {"resin_bottle", "on", "storage_area"},
                                                      {"roller", "near", "mold"},
                                                      {"human", "holds", "brush_1"},
                                                      {"ghost", "on", "mold"}};

  json patch = json::object();
  if (chance(rng, 0.6)) {
    int n = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int i = 0; i < n; ++i) {
      const auto& [name, values] = pick(rng, state);
      patch["state"][name] = pick(rng, values);
    }
  }
  if (chance(rng, 0.5)) {
    const auto& object = pick(rng, objects);
    patch["objects"][object]["location"] = pick(rng, locations);
    if (chance(rng, 0.3)) patch["objects"][object]["held_by"] = chance(rng, 0.8) ? json("human") : json("nobody");
  }
  if (chance(rng, 0.4)) patch["steps"][pick(rng, steps)] = pick(rng, statuses);
  if (chance(rng, 0.2)) patch["robot"]["status"] = pick(rng, robot);
  if (chance(rng, 0.3)) {
    patch["events"] = json::array();
    patch["events"].push_back({{"type", "note"}, {"n", std::uniform_int_distribution<int>(0, 99)(rng)}});
    if (chance(rng, 0.1)) patch["events"].push_back("bad event");
  }
  if (chance(rng, 0.2)) {
    const auto& r = pick(rng, relations);
    patch["relations"][chance(rng, 0.5) ? "add" : "remove"] =
        json::array({{{"subject", r.subject}, {"relation", r.relation}, {"object", r.object}}});
  }
  if (chance(rng, 0.2)) {
    patch["extensions"]["operator"][chance(rng, 0.5) ? "heart_rate" : "stress"] =
        chance(rng, 0.3) ? json(nullptr) : json(std::uniform_int_distribution<int>(60, 120)(rng));
  }
  if (chance(rng, 0.05)) patch["sate"] = json::object();  // a typo
  if (chance(rng, 0.2)) patch["partial"] = true;
  return patch;
}


// cycles[c] = the evidence submitted during cycle c, in generation order.
using Sequence = std::vector<std::vector<Evidence>>;

Sequence random_sequence(std::uint64_t seed, int cycles) {
  static const std::vector<std::string> sources = {"perception", "intent", "sound", "operator", "wearable", "a", "b"};
  Rng rng(seed);
  Sequence sequence(static_cast<std::size_t>(cycles));
  for (int c = 0; c < cycles; ++c) {
    int n = std::uniform_int_distribution<int>(0, 8)(rng);
    for (int i = 0; i < n; ++i) {
      Evidence evidence;
      evidence.source = pick(rng, sources);
      // Few distinct times, so ties exercise the source-name and sequence tie-breaks.
      evidence.t = c + 0.5 * std::uniform_int_distribution<int>(0, 1)(rng);
      evidence.confidence = 0.5;
      evidence.patch = random_patch(rng);
      sequence[static_cast<std::size_t>(c)].push_back(std::move(evidence));
    }
  }
  return sequence;
}

struct Outcome {
  std::vector<std::uint64_t> digests;
  std::string final_snapshot;
  std::map<std::string, std::uint64_t> refused;
};

enum class Mode { in_order, shuffled, threaded };

Outcome run(const Sequence& sequence, Mode mode, std::uint64_t seed) {
  Rng rng(seed);
  WorldModel model(hand_layup_spec());
  Outcome outcome;
  for (std::size_t c = 0; c < sequence.size(); ++c) {
    const auto& batch = sequence[c];
    // Per-source order is kept (a source submits from one thread); across sources any
    // order or interleaving is allowed.
    std::map<std::string, std::vector<const Evidence*>> by_source;
    for (const auto& evidence : batch) by_source[evidence.source].push_back(&evidence);
    if (mode == Mode::in_order) {
      for (const auto& evidence : batch) model.submit(evidence);
    } else if (mode == Mode::shuffled) {
      std::vector<std::string> order;
      for (const auto& evidence : batch) order.push_back(evidence.source);
      std::shuffle(order.begin(), order.end(), rng);
      std::map<std::string, std::size_t> next;
      for (const auto& source : order) model.submit(*by_source[source][next[source]++]);
    } else {
      std::vector<std::vector<const Evidence*>> lanes(3);
      for (const auto& [source, items] : by_source) {
        auto& lane = lanes[std::uniform_int_distribution<std::size_t>(0, lanes.size() - 1)(rng)];
        lane.insert(lane.end(), items.begin(), items.end());
      }
      std::vector<std::thread> threads;
      for (const auto& lane : lanes) {
        threads.emplace_back([&model, &lane] {
          for (const Evidence* evidence : lane) {
            model.submit(*evidence);
            std::this_thread::yield();
          }
        });
      }
      for (auto& thread : threads) thread.join();
    }
    CycleReport report = model.commit_cycle(c + 1, static_cast<double>(c) + 1.0);
    outcome.digests.push_back(report.digest);
  }
  outcome.final_snapshot = model.snapshot()->text();
  for (const auto& [source, stats] : model.source_stats()) outcome.refused[source] = stats.refused_writes;
  return outcome;
}

}  // namespace

TEST_CASE("Property: same evidence, same snapshot and digest, whatever the interleaving", "[world][property]") {
  spdlog::set_level(spdlog::level::off);
  constexpr int kSequences = 2000;
  constexpr int kCycles = 6;
  std::size_t distinct_digests = 0;
  for (std::uint64_t seed = 1; seed <= kSequences; ++seed) {
    Sequence sequence = random_sequence(seed, kCycles);
    Outcome reference = run(sequence, Mode::in_order, seed);
    Outcome shuffled = run(sequence, Mode::shuffled, seed * 7919);
    Outcome threaded = run(sequence, Mode::threaded, seed * 104729);
    INFO("sequence seed " << seed);
    REQUIRE(shuffled.digests == reference.digests);
    REQUIRE(threaded.digests == reference.digests);
    REQUIRE(shuffled.final_snapshot == reference.final_snapshot);
    REQUIRE(threaded.final_snapshot == reference.final_snapshot);
    REQUIRE(threaded.refused == reference.refused);
    if (reference.digests.front() != reference.digests.back()) ++distinct_digests;
  }
  spdlog::set_level(spdlog::level::info);
  // The generator really changes digest-relevant state in most sequences.
  CHECK(distinct_digests > kSequences / 2);
}
