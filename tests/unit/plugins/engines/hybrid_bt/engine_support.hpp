// Shared helpers of the decision-engine tests: the hand-layup fixture task (and the shipped
// cuboid_sorting task for template skills and the goal), snapshots made
// by the real world model (so the engine reads exactly what the runtime publishes), and a
// scripted model provider with canned chat-completion bodies.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "auraplug/hybrid_bt/engine.hpp"
#include "auraplug/hybrid_bt/tree.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"
#include "aura/world/world_model.hpp"

namespace engine_test {

inline std::filesystem::path fixture_dir() {
  return std::filesystem::path(AURA_SOURCE_DIR) / "tests" / "fixtures" / "engine" / "hand_layup";
}

inline std::shared_ptr<const aura::task::Task> hand_layup() {
  static const auto task = std::make_shared<const aura::task::Task>(aura::task::load_task(fixture_dir()));
  return task;
}

// The shipped cuboid-sorting task: template skills only, a profile goal.
inline std::shared_ptr<const aura::task::Task> cuboid_sorting() {
  static const auto task = std::make_shared<const aura::task::Task>(
      aura::task::load_task(std::filesystem::path(AURA_SOURCE_DIR) / "tasks" / "cuboid_sorting"));
  return task;
}

inline aura::hybrid_bt::CompiledTree tree(aura::hybrid_bt::Mode mode, nlohmann::json extra = nlohmann::json::object()) {
  extra["mode"] = aura::hybrid_bt::to_string(mode);
  return aura::hybrid_bt::compile_tree(hand_layup(), aura::hybrid_bt::parse_engine_config(extra, "test config"));
}

// A world model over the fixture. patch() queues evidence; commit() folds it into one cycle
// and returns the published snapshot JSON.
class World {
 public:
  explicit World(const aura::task::Task& task = *hand_layup()) : model_(aura::world::world_spec_from_task(task)) {}

  World& patch(nlohmann::json patch, std::string source = "test") {
    aura::world::Evidence evidence;
    evidence.source = std::move(source);
    evidence.t = t_;
    evidence.patch = std::move(patch);
    model_.submit(std::move(evidence));
    return *this;
  }
  nlohmann::json commit(double t) {
    t_ = t;
    model_.commit_cycle(++cycle_, t);
    return model_.snapshot()->json();
  }
  void record(const nlohmann::json& decision) { model_.record_decision(decision); }
  aura::world::WorldModel& model() { return model_; }

 private:
  aura::world::WorldModel model_;
  std::uint64_t cycle_ = 0;
  double t_ = 0.0;
};

// One snapshot from patches applied at once.
inline nlohmann::json snapshot(const std::vector<nlohmann::json>& patches, double t = 10.0) {
  World world;
  for (const auto& p : patches) world.patch(p);
  return world.commit(t);
}

inline nlohmann::json steps_done(const std::vector<std::string>& ids) {
  nlohmann::json steps = nlohmann::json::object();
  for (const auto& id : ids) steps[id] = "completed";
  return {{"steps", steps}};
}

inline nlohmann::json skill_status(const std::string& skill, const std::string& status, int runs = 1) {
  return {{"extensions", {{"skills", {{skill, {{"status", status}, {"runs", runs}}}}}}}};
}

// An OpenAI chat completion body whose message content is `content`.
inline std::string completion(const std::string& content) {
  nlohmann::json body = {{"id", "chatcmpl-test"},
                         {"object", "chat.completion"},
                         {"choices", {{{"index", 0},
                                       {"message", {{"role", "assistant"}, {"content", content}}},
                                       {"finish_reason", "stop"}}}}};
  return body.dump();
}

inline std::string answer(const std::string& decision, const nlohmann::json& action, const std::string& message = "",
                          double confidence = 0.8, const std::string& reason = "test") {
  return completion(nlohmann::json{{"decision", decision}, {"action", action}, {"message", message},
                                   {"confidence", confidence}, {"reason", reason}}
                        .dump());
}

// A model provider with canned answers: records every request and answers with `reply`.
struct FakeModel {
  std::vector<nlohmann::json> requests;
  std::function<std::string(const nlohmann::json&)> reply = [](const nlohmann::json&) -> std::string {
    throw std::runtime_error("unexpected model call");
  };
  aura::hybrid_bt::ModelChat chat() {
    return [this](const std::string& request) {
      requests.push_back(nlohmann::json::parse(request));
      return reply(requests.back());
    };
  }
};

}  // namespace engine_test
