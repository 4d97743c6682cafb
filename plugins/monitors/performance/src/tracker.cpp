#include "auraplug/performance/tracker.hpp"

#include <algorithm>
#include <stdexcept>

namespace aura::performance {
namespace {

const nlohmann::json& at(const nlohmann::json& j, const char* key) {
  static const nlohmann::json empty = nlohmann::json::object();
  if (!j.is_object()) return empty;
  const auto it = j.find(key);
  return it == j.end() ? empty : *it;
}

std::string text_of(const nlohmann::json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (auto v = task::value_from_json(j)) return task::format_value(*v);
  return j.dump();
}

void put_state(nlohmann::json& patch, const std::string& skill, nlohmann::json state) {
  patch["extensions"]["performance"]["skills"][skill] = std::move(state);
}

}  // namespace

Config parse_config(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("performance: config: expected an object");
  Config c;
  c.observer = j.value("observer", c.observer);
  c.stall_factor = j.value("stall_factor", c.stall_factor);
  c.stall_margin_s = j.value("stall_margin_s", c.stall_margin_s);
  c.start_timeout_s = j.value("start_timeout_s", c.start_timeout_s);
  c.effect_timeout_s = j.value("effect_timeout_s", c.effect_timeout_s);
  if (j.contains("robot_error_on")) c.robot_error_on = j["robot_error_on"].get<std::vector<std::string>>();
  return c;
}

Tracker::Tracker(const task::Task& task, Config config) : task_(task), config_(std::move(config)) {}

void Tracker::fail(Run& run, const std::string& failure_class, const std::string& detail, nlohmann::json& patch) {
  failures_.push_back({run.skill, failure_class, detail});
  run.state = "failed";
  patch["events"].push_back({{"type", "skill_failure"}, {"class", failure_class}, {"skill", run.skill}, {"detail", detail}});
  put_state(patch, run.skill, {{"state", "failed"}, {"class", failure_class}, {"detail", detail}, {"run", run.number}});
  if (std::find(config_.robot_error_on.begin(), config_.robot_error_on.end(), failure_class) != config_.robot_error_on.end())
    patch["robot"] = {{"status", "error"}};
}

void Tracker::check_effects(Run& run, const nlohmann::json& snapshot, double t, nlohmann::json& patch) {
  const nlohmann::json& report = at(at(snapshot, "monitors"), config_.observer.c_str());
  const auto report_t = report.find("t");
  if (report_t != report.end() && report_t->is_number() && report_t->get<double>() >= run.end - 1e-9) {
    const nlohmann::json& objects = at(at(report, "result"), "objects");
    for (auto it = run.pending.begin(); it != run.pending.end();) {
      const nlohmann::json& attrs = at(objects, it->object.c_str());
      const auto seen = attrs.find(it->attribute);
      if (seen == attrs.end()) {
        ++it;
        continue;
      }
      const std::string value = text_of(*seen);
      if (value == it->value) {
        it = run.pending.erase(it);
        continue;
      }
      if (it->attribute == "location" && value != "unknown" && value != it->before) {
        fail(run, "dropped_object",
             it->object + " seen at " + value + " after " + run.skill + ", expected " + it->value + " (was at " + it->before + ")",
             patch);
        return;
      }
      ++it;
    }
  }
  if (run.pending.empty()) {
    run.state = "ok";
    put_state(patch, run.skill, {{"state", "ok"}, {"run", run.number}});
    return;
  }
  if (t - run.end > config_.effect_timeout_s + 1e-9) {
    std::string missing;
    for (const auto& e : run.pending) missing += (missing.empty() ? "" : ", ") + e.object + "." + e.attribute + " == " + e.value;
    fail(run, "effect_not_observed",
         config_.observer + " did not report " + missing + " within " + text_of(config_.effect_timeout_s) + " s of the end",
         patch);
  }
}

std::optional<nlohmann::json> Tracker::observe(const nlohmann::json& snapshot) {
  const double t = snapshot.value("t", 0.0);
  nlohmann::json patch = nlohmann::json::object();
  const nlohmann::json& skills = at(at(snapshot, "extensions"), "skills");

  // A new EXECUTE_ACTION decision: its skill must start within start_timeout_s.
  const std::int64_t decisions = snapshot.value("decisions", std::int64_t{0});
  const nlohmann::json& decision = at(snapshot, "last_decision");
  if (decisions > decisions_seen_ && decision.value("type", std::string()) == "EXECUTE_ACTION" &&
      decision.contains("action") && decision["action"].is_string()) {
    const std::string skill = decision["action"].get<std::string>();
    if (!awaiting_start_ || awaiting_start_->first != skill) {
      awaiting_start_ = {skill, t};
      runs_at_decision_ = runs_seen_[skill];
    }
  }
  decisions_seen_ = std::max(decisions_seen_, decisions);

  for (const auto& [id, entry] : skills.items()) {
    const std::int64_t runs = entry.value("runs", std::int64_t{0});
    const std::string status = entry.value("status", std::string());
    if (runs > runs_seen_[id]) {
      runs_seen_[id] = runs;
      Run run{id, runs, entry.value("last_start", t), 0.0, "running", false, {}};
      if (const task::Skill* skill = task_.find_skill(id)) {
        for (const auto& effect : skill->effects) {
          const auto dot = effect.field.find('.');
          if (dot == std::string::npos || !task_.scene.find_object(effect.field.substr(0, dot))) continue;
          Effect e{effect.field.substr(0, dot), effect.field.substr(dot + 1), task::format_value(effect.value), ""};
          e.before = text_of(at(at(at(snapshot, "objects"), e.object.c_str()), e.attribute.c_str()));
          run.pending.push_back(std::move(e));
        }
      }
      runs_[id] = run;
      put_state(patch, id, {{"state", "running"}, {"run", runs}});
    }
    const auto it = runs_.find(id);
    if (it == runs_.end()) continue;
    Run& run = it->second;
    if (run.state == "running") {
      const task::Skill* skill = task_.find_skill(id);
      const double limit = skill ? skill->estimated_duration_s * config_.stall_factor + config_.stall_margin_s : 0.0;
      if (status == "running") {
        if (skill && skill->estimated_duration_s > 0 && !run.stall_reported && t - run.start > limit + 1e-9) {
          run.stall_reported = true;
          fail(run, "stalled",
               id + " running for " + text_of(t - run.start) + " s, estimated " + text_of(skill->estimated_duration_s) + " s",
               patch);
        }
      } else if (status == "succeeded") {
        run.end = entry.value("last_end", t);
        run.state = "checking";
        put_state(patch, id, {{"state", "checking"}, {"run", run.number}});
      } else {
        run.state = status;  // failed / cancelled: the runtime reported it already
        put_state(patch, id, {{"state", status}, {"run", run.number}});
      }
    }
    if (run.state == "checking") check_effects(run, snapshot, t, patch);
  }

  for (const auto& event : at(snapshot, "events").is_array() ? snapshot["events"] : nlohmann::json::array()) {
    if (event.value("type", std::string()) != "skill_rejected" || !event.contains("skill")) continue;
    Run rejected{event["skill"].get<std::string>(), 0, t, t, "", false, {}};
    fail(rejected, "not_started", "the runtime rejected it: " + event.value("message", std::string()), patch);
    if (awaiting_start_ && awaiting_start_->first == rejected.skill) awaiting_start_.reset();
  }
  if (awaiting_start_) {
    const auto& [skill, decided] = *awaiting_start_;
    if (runs_seen_[skill] > runs_at_decision_) {
      awaiting_start_.reset();
    } else if (t - decided > config_.start_timeout_s + 1e-9) {
      Run missing{skill, 0, decided, decided, "", false, {}};
      fail(missing, "not_started", "decided at " + text_of(decided) + " s, no run began within " +
                                       text_of(config_.start_timeout_s) + " s",
           patch);
      awaiting_start_.reset();
    }
  }
  if (patch.empty()) return std::nullopt;
  return patch;
}

}  // namespace aura::performance
