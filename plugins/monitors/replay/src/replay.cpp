#include "auraplug/replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "aura/eval/intent.hpp"

namespace aura::replay {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

constexpr std::uint64_t kSaltDrop = 1;
constexpr std::uint64_t kSaltJitter = 2;
constexpr std::uint64_t kSaltFlip = 1000;    // + step position
constexpr std::uint64_t kSaltFlipTo = 2000;  // + step position

std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

double noise_uniform(std::uint64_t seed, std::uint64_t index, std::uint64_t salt) {
  const std::uint64_t h = splitmix64(seed ^ splitmix64(index ^ splitmix64(salt)));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

ReplayConfig parse_config(const nlohmann::json& config) {
  ReplayConfig out;
  if (!config.is_object()) return out;
  if (config.value("from", std::string("annotations")) == "events") out.from = ReplayConfig::From::events;
  out.annotations = config.value("annotations", out.annotations);
  out.delay_s = config.value("delay_s", out.delay_s);
  out.log = config.value("log", out.log);
  if (auto c = config.find("confidence"); c != config.end() && c->is_number()) out.confidence = c->get<double>();
  if (auto l = config.find("latency_s"); l != config.end() && l->is_number()) out.latency_s = l->get<double>();
  if (auto v = config.find("variables"); v != config.end() && v->is_array()) {
    out.variables.emplace();
    for (const auto& name : *v)
      if (name.is_string()) out.variables->push_back(name.get<std::string>());
  }
  if (auto n = config.find("noise"); n != config.end() && n->is_object()) {
    out.noise.seed = n->value("seed", std::uint64_t{0});
    out.noise.drop = n->value("drop", 0.0);
    out.noise.flip = n->value("flip", 0.0);
    out.noise.jitter_s = n->value("jitter_s", 0.0);
  }
  return out;
}

nlohmann::json Belief::evidence() const {
  nlohmann::json patch = {{"steps", nlohmann::json::object()}};
  for (const auto& [step, status] : steps) patch["steps"][step] = status;
  if (!state.empty()) patch["state"] = state;
  return patch;
}

nlohmann::json Belief::record(double t) const {
  nlohmann::json r = {{"t", t}, {"steps", nlohmann::json::object()}, {"current_action", current_action},
                      {"next_action", next_action}, {"state", state}, {"source_t", source_t}};
  for (const auto& [step, status] : steps) r["steps"][step] = status;
  if (!flipped.empty()) r["flipped"] = flipped;
  return r;
}

std::vector<std::string> check_annotations(const eval::Annotations& annotations, const support::TaskModel& task,
                                           const std::string& file) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < annotations.steps.size(); ++i) {
    const auto& id = annotations.steps[i].step;
    if (!task.step(id))
      out.push_back(file + ": /steps/" + std::to_string(i) + "/step: \"" + id + "\" is not a step of the task's DAG");
  }
  for (std::size_t i = 0; i < annotations.state_keyframes.size(); ++i) {
    for (const auto& [name, value] : annotations.state_keyframes[i].state.items()) {
      const std::string problem = task.check_value(name, value);
      if (!problem.empty())
        out.push_back(file + ": /state_keyframes/" + std::to_string(i) + "/state/" + name + ": " + problem);
    }
  }
  return out;
}

std::string derive_current_action(const support::TaskModel& task, const std::map<std::string, std::string>& steps,
                                  const std::map<std::string, double>& in_progress_since) {
  std::string best = eval::kIdleAction;
  double best_t = -1e300;
  for (const auto& s : task.steps) {
    auto it = steps.find(s.id);
    if (it == steps.end() || it->second != "in_progress") continue;
    auto since = in_progress_since.find(s.id);
    const double t = since == in_progress_since.end() ? -1e299 : since->second;
    if (t > best_t) {
      best = s.id;
      best_t = t;
    }
  }
  return best;
}

std::string derive_next_action(const support::TaskModel& task, const std::map<std::string, std::string>& steps) {
  const auto status = [&](const std::string& id) {
    auto it = steps.find(id);
    return it == steps.end() ? std::string("pending") : it->second;
  };
  for (const auto& s : task.steps) {
    if (status(s.id) != "pending") continue;
    if (std::none_of(s.depends_on.begin(), s.depends_on.end(),
                     [&](const std::string& d) { return status(d) == "pending"; }))
      return s.id;
  }
  return eval::kNoNextAction;
}

namespace {

// The owners of `variable` when none of them is a replay instance ("": replay may write it).
std::string other_owners(const support::TaskModel& task, const support::Variable& variable) {
  std::string others;
  for (const auto& owner : variable.owners) {
    auto plugin = task.monitor_plugins.find(owner);
    if (plugin != task.monitor_plugins.end() && plugin->second == "replay") return {};
    others += (others.empty() ? "" : ", ") + owner;
  }
  return others;
}

}  // namespace

std::vector<std::string> written_variables(const ReplayConfig& config, const support::TaskModel& task) {
  std::vector<std::string> out;
  if (!config.variables) {
    for (const auto& [name, variable] : task.variables)
      if (other_owners(task, variable).empty()) out.push_back(name);
    return out;
  }
  for (std::size_t i = 0; i < config.variables->size(); ++i) {
    const std::string& name = (*config.variables)[i];
    const std::string at = "config /variables/" + std::to_string(i) + ": ";
    auto it = task.variables.find(name);
    if (it == task.variables.end())
      throw std::invalid_argument(at + "found \"" + name + "\", expected a state variable of the task");
    if (const std::string others = other_owners(task, it->second); !others.empty())
      throw std::invalid_argument(at + "found \"" + name + "\", which is owned by " + others +
                                  " (only its owners may write it), expected a variable no other monitor owns");
    out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

Replayer::Replayer(ReplayConfig config, support::TaskModel task)
    : config_(std::move(config)), task_(std::move(task)), variables_(written_variables(config_, task_)) {}

nlohmann::json Replayer::evidence(const Belief& belief) const {
  nlohmann::json patch = belief.evidence();
  if (config_.confidence) patch["confidence"] = *config_.confidence;
  auto state = patch.find("state");
  if (state == patch.end()) return patch;
  for (auto it = state->begin(); it != state->end();) {
    if (std::binary_search(variables_.begin(), variables_.end(), it.key())) ++it;
    else it = state->erase(it);
  }
  if (state->empty()) patch.erase("state");
  return patch;
}

void Replayer::schedule(Belief belief) {
  belief.index = next_index_++;
  const Noise& n = config_.noise;
  if (n.drop > 0 && noise_uniform(n.seed, belief.index, kSaltDrop) < n.drop) {
    ++dropped_;
    return;
  }
  double delay = config_.delay_s;
  if (n.jitter_s > 0) delay += (2.0 * noise_uniform(n.seed, belief.index, kSaltJitter) - 1.0) * n.jitter_s;
  belief.release_ns = std::max(last_release_ns_, to_ns(belief.source_t + std::max(0.0, delay)));
  last_release_ns_ = belief.release_ns;
  if (n.flip > 0) {
    std::uint64_t k = 0;
    for (auto& [step, status] : belief.steps) {
      ++k;
      if (noise_uniform(n.seed, belief.index, kSaltFlip + k) >= n.flip) continue;
      std::vector<std::string> others;
      for (const char* s : support::kStatuses)
        if (status != s) others.emplace_back(s);
      status = others[noise_uniform(n.seed, belief.index, kSaltFlipTo + k) < 0.5 ? 0 : 1];
      belief.flipped.push_back(step);
    }
  }
  queue_.push_back(std::move(belief));
}

void Replayer::schedule_annotations(const eval::Annotations& annotations) {
  std::set<double> points;
  for (const auto& s : annotations.steps) {
    points.insert(s.start);
    points.insert(s.end);
  }
  for (const auto& k : annotations.state_keyframes) points.insert(k.t);
  for (double t : points) {
    const eval::IntentGroundTruth truth = eval::intent_ground_truth(annotations, t);
    Belief b;
    b.source_t = t;
    b.steps = truth.steps;
    b.current_action = truth.current_action;
    b.next_action = truth.next_action;
    b.state = truth.state;
    schedule(std::move(b));
  }
}

void Replayer::schedule_event(const nlohmann::json& event) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("step_state event: " + what); };
  if (!event.is_object()) fail("expected a JSON object");
  auto t = event.find("t");
  if (t == event.end() || !t->is_number() || !std::isfinite(t->get<double>()) || t->get<double>() < 0)
    fail("/t: expected a time >= 0 (seconds)");
  auto steps = event.find("steps");
  if (steps == event.end() || !steps->is_object()) fail("/steps: expected an object step id -> status");
  Belief b;
  b.source_t = t->get<double>();
  for (const auto& [id, status] : steps->items()) {
    if (!task_.step(id)) fail("/steps/" + id + ": \"" + id + "\" is not a step of the task's DAG");
    if (!status.is_string() || !support::is_status(status.get<std::string>()))
      fail("/steps/" + id + ": found " + support::describe(status) + ", expected completed, in_progress or pending");
    event_steps_[id] = status.get<std::string>();
    if (event_steps_[id] == "in_progress") in_progress_since_.emplace(id, b.source_t);
    else in_progress_since_.erase(id);
  }
  if (auto state = event.find("state"); state != event.end()) {
    if (!state->is_object()) fail("/state: expected an object of state variables");
    for (const auto& [name, value] : state->items()) {
      const std::string problem = task_.check_value(name, value);
      if (!problem.empty()) fail("/state/" + name + ": " + problem);
      event_state_[name] = value;
    }
  }
  b.steps = event_steps_;
  b.state = event_state_;
  const auto text = [&](const char* key, std::string fallback) {
    auto it = event.find(key);
    return it != event.end() && it->is_string() ? it->get<std::string>() : fallback;
  };
  b.current_action = text("current_action", derive_current_action(task_, b.steps, in_progress_since_));
  b.next_action = text("next_action", derive_next_action(task_, b.steps));
  schedule(std::move(b));
}

std::optional<Belief> Replayer::take_due(std::int64_t now_ns) {
  std::optional<Belief> out;
  while (!queue_.empty() && queue_.front().release_ns <= now_ns) {
    out = std::move(queue_.front());
    queue_.pop_front();
  }
  return out;
}

}  // namespace aura::replay
