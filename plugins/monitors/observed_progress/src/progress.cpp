#include "auraplug/observed_progress/progress.hpp"

#include <algorithm>
#include <cmath>

namespace aura::observed_progress {
namespace {

double dist(cv::Point2d a, cv::Point2d b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

WorldView WorldView::from_snapshot(const nlohmann::json& snapshot) {
  WorldView view;
  if (!snapshot.is_object()) return view;
  if (const auto o = snapshot.find("objects"); o != snapshot.end() && o->is_object())
    for (const auto& [id, entry] : o->items())
      if (entry.is_object() && entry.contains("location") && entry["location"].is_string())
        view.locations[id] = entry["location"];
  if (const auto s = snapshot.find("steps"); s != snapshot.end() && s->is_object())
    for (const auto& [id, status] : s->items())
      if (status.is_string()) view.steps[id] = status;
  const auto ext = snapshot.find("extensions");
  if (ext == snapshot.end() || !ext->is_object()) return view;
  const auto perception = ext->find("x-perception");
  if (perception == ext->end() || !perception->is_object() || !perception->contains("objects")) return view;
  for (const auto& [id, entry] : (*perception)["objects"].items()) {
    if (!entry.is_object() || !entry.value("visible", false)) continue;
    const auto c = entry.find("centroid");
    if (c != entry.end() && c->is_array() && c->size() == 2 && (*c)[0].is_number() && (*c)[1].is_number())
      view.centroids[id] = {(*c)[0].get<double>(), (*c)[1].get<double>()};
  }
  return view;
}

nlohmann::json Belief::record(double t) const {
  return {{"t", t},
          {"steps", steps},
          {"current_action", current_action},
          {"next_action", next_action},
          {"next_action_confidence", next_confidence},
          {"state", state},
          {"why", why}};
}

ProgressTracker::ProgressTracker(ProgressConfig config, support::TaskModel task, std::set<std::string> writable)
    : config_(std::move(config)), task_(std::move(task)), writable_(std::move(writable)) {
  for (const auto& s : task_.steps) status_[s.id] = "pending";
  refresh_belief();
}

const StepCues* ProgressTracker::cues(const std::string& step) const {
  const auto it = config_.steps.find(step);
  return it == config_.steps.end() ? nullptr : &it->second;
}

double ProgressTracker::radius(const std::string& zone) const {
  const auto z = config_.zones.find(zone);
  return z != config_.zones.end() && z->second.radius_px ? *z->second.radius_px : config_.radius_px;
}

std::optional<cv::Point2d> ProgressTracker::zone_center(const std::string& zone) const {
  if (const auto c = world_.centroids.find(zone); c != world_.centroids.end()) return c->second;
  if (const auto z = config_.zones.find(zone); z != config_.zones.end() && z->second.center_px) return z->second.center_px;
  return std::nullopt;
}

void ProgressTracker::set_world(const WorldView& world) { world_ = world; }

bool ProgressTracker::at(const std::string& zone, double t) const {
  const auto since = in_zone_since_.find(zone);
  return since != in_zone_since_.end() && t - since->second >= config_.dwell_s;
}

bool ProgressTracker::near_any(const std::vector<std::string>& zones, const std::vector<Hand>& hands) const {
  for (const auto& z : zones) {
    const auto c = zone_center(z);
    if (!c) continue;
    for (const auto& h : hands)
      if (std::min(dist(h.position, *c), dist(h.tip, *c)) <= radius(z)) return true;
  }
  return false;
}

bool ProgressTracker::apart(const std::string& zone, const std::vector<std::string>& from) const {
  const auto c = zone_center(zone);
  if (!c) return false;
  for (const auto& z : from) {
    const auto d = zone_center(z);
    if (d && dist(*c, *d) <= radius(zone) + radius(z)) return false;
  }
  return true;
}

std::vector<std::string> ProgressTracker::candidates(const std::string& active) const {
  std::vector<std::string> out;
  for (const auto& s : task_.steps) {
    if (s.id == active || status_.at(s.id) != "pending") continue;
    const bool ready = std::all_of(s.depends_on.begin(), s.depends_on.end(), [&](const std::string& d) {
      return d == active || (status_.count(d) && status_.at(d) == "completed");
    });
    if (ready) out.push_back(s.id);
  }
  return out;
}

void ProgressTracker::start(const std::string& step, double t, const std::string& why) {
  status_[step] = "in_progress";
  active_ = step;
  active_since_ = last_near_active_ = t;
  frames_active_ = frames_near_active_ = 0;
  why_ = step + " started: " + why;
}

void ProgressTracker::complete(std::string step, const std::string& why) {  // by value: often active_
  status_[step] = "completed";
  if (active_ == step) {
    if (frames_active_ > 0) fit_ = static_cast<double>(frames_near_active_) / static_cast<double>(frames_active_);
    active_.clear();
  }
  if (const StepCues* c = cues(step))
    for (const auto& [variable, value] : c->sets.items())
      if (writable_.count(variable)) state_[variable] = value;
  why_ = step + " completed: " + why;
}

bool ProgressTracker::advance(double t) {
  for (const auto& s : task_.steps) {  // the world's completions (a robot skill's effects)
    const auto w = world_.steps.find(s.id);
    if (w != world_.steps.end() && w->second == "completed" && status_[s.id] != "completed") {
      complete(s.id, "the world model reports it");
      return true;
    }
  }
  for (const auto& id : candidates(active_)) {  // steps with no cues follow their dependencies
    const StepCues* c = cues(id);
    const support::Step* step = task_.step(id);
    const bool deps_done = std::all_of(step->depends_on.begin(), step->depends_on.end(),
                                       [&](const std::string& d) { return status_.at(d) == "completed"; });
    if (c && c->cues.empty() && deps_done) {
      complete(id, "no cues; its dependencies are completed");
      return true;
    }
  }
  const auto first_at = [&](const std::vector<std::string>& ids) -> std::optional<std::string> {
    for (const auto& id : ids) {
      const StepCues* c = cues(id);
      if (c && !c->cues.empty() && at(c->cues.front(), t)) return id;
    }
    return std::nullopt;
  };
  if (active_.empty()) {
    if (const auto next = first_at(candidates(""))) {
      start(*next, t, "a hand at " + cues(*next)->cues.front());
      return true;
    }
    return false;
  }
  const StepCues& a = *cues(active_);
  const double elapsed = t - active_since_;
  const bool done_when = !a.done_when.empty() && std::all_of(a.done_when.begin(), a.done_when.end(), [&](const auto& kv) {
    const auto loc = world_.locations.find(kv.first);
    return loc != world_.locations.end() && loc->second == kv.second;
  });
  if (done_when) {
    complete(active_, "its objects are where it puts them");
    return true;
  }
  const bool enough = elapsed >= config_.min_fraction * a.expected_s;
  if (const auto next = first_at(candidates(active_))) {
    const std::string& cue = cues(*next)->cues.front();
    const bool elsewhere = apart(cue, a.cues);
    if ((elsewhere && enough) || elapsed >= a.expected_s) {
      const std::string done = active_;
      complete(done, elsewhere ? "a hand moved on to " + cue : "its expected " + std::to_string(a.expected_s).substr(0, 4) +
                                                                   " s passed and a hand is at " + cue);
      const std::string why = why_;
      start(*next, t, "a hand at " + cue);
      why_ = why + "; " + why_;
      return true;
    }
  }
  if (a.done_when.empty() && enough && t - last_near_active_ >= config_.away_s) {
    complete(active_, "no hand near its cues for " + std::to_string(t - last_near_active_).substr(0, 4) + " s");
    return true;
  }
  return false;
}

bool ProgressTracker::update(double t, const std::vector<Hand>& hands) {
  std::set<std::string> zones;
  for (const auto& [id, c] : config_.steps) zones.insert(c.cues.begin(), c.cues.end());
  for (const auto& z : zones) {
    if (near_any({z}, hands)) in_zone_since_.emplace(z, t);
    else in_zone_since_.erase(z);
  }
  if (!active_.empty()) {
    ++frames_active_;
    if (near_any(cues(active_)->cues, hands)) {
      ++frames_near_active_;
      last_near_active_ = t;
    }
  }
  bool changed = false;
  for (int i = 0; i < 8 && advance(t); ++i) changed = true;  // cascades (start, then a no-cue step)
  const nlohmann::json before = belief_.state;
  refresh_belief();
  if (changed) return true;
  if (before == belief_.state) return false;
  why_ = belief_.why = "objects moved (the steps did not change)";
  return true;
}

void ProgressTracker::refresh_belief() {
  belief_.steps = status_;
  belief_.current_action = active_.empty() ? "idle" : active_;
  const auto next = candidates(active_);
  belief_.next_action = next.empty() ? "none" : next.front();
  belief_.next_confidence = next.empty() ? 0.0 : std::round(fit_ / static_cast<double>(next.size()) * 1000.0) / 1000.0;
  belief_.why = why_;
  nlohmann::json state = state_;
  const auto put = [&](const std::string& variable, const nlohmann::json& value) {
    if (writable_.count(variable) && task_.variables.count(variable) && task_.check_value(variable, value).empty())
      state[variable] = value;
  };
  put("current_action", active_.empty() ? "none" : active_);
  const std::string phase_of = !active_.empty() ? active_ : belief_.next_action;
  if (const support::Step* s = task_.step(phase_of); s && !s->phase.empty()) put("current_phase", s->phase);
  put("predicted_next_action", belief_.next_action);
  put("predicted_next_action_confidence", belief_.next_confidence);
  for (const auto& [variable, object] : config_.locations)
    if (const auto loc = world_.locations.find(object); loc != world_.locations.end()) put(variable, loc->second);
  belief_.state = std::move(state);
}

nlohmann::json ProgressTracker::evidence() const {
  return {{"steps", belief_.steps},
          {"state", belief_.state},
          {"confidence", std::round(std::max(0.3, fit_) * 1000.0) / 1000.0}};
}

}  // namespace aura::observed_progress
