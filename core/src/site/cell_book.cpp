#include "aura/site/cell_book.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include <spdlog/spdlog.h>

namespace aura::site {

namespace {

using json = nlohmann::json;

constexpr std::array<std::string_view, 4> kStates = {"online", "running", "finished", "offline"};
constexpr std::array<std::string_view, 8> kDecisionKeys = {"t",      "cycle",      "decision", "action",
                                                           "target", "confidence", "message",  "reason"};

double seconds(CellBook::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// <prefix>/<cell>/<leaf> into {cell, leaf}; nullopt for any other topic.
std::optional<std::pair<std::string, std::string>> split_topic(const std::string& prefix, const std::string& topic) {
  if (topic.size() <= prefix.size() + 1 || topic.compare(0, prefix.size(), prefix) != 0 || topic[prefix.size()] != '/')
    return std::nullopt;
  const std::string rest = topic.substr(prefix.size() + 1);
  const auto slash = rest.find('/');
  if (slash == 0 || slash == std::string::npos || rest.find('/', slash + 1) != std::string::npos) return std::nullopt;
  std::string leaf = rest.substr(slash + 1);
  if (leaf != "status" && leaf != "decisions" && leaf != "snapshot") return std::nullopt;
  return std::pair{rest.substr(0, slash), std::move(leaf)};
}

// The decision row's fields a dashboard shows (the trace and parameters stay out).
json decision_summary(const json& row) {
  json out = json::object();
  for (const std::string_view key : kDecisionKeys)
    if (const auto it = row.find(key); it != row.end()) out[std::string(key)] = *it;
  return out;
}

// from[key], or nullptr when `from` is no object or lacks it.
const json* field(const json& from, const char* key) {
  if (!from.is_object()) return nullptr;
  const auto it = from.find(key);
  return it == from.end() ? nullptr : &*it;
}

}  // namespace

json snapshot_summary(const json& snapshot) {
  json out = json::object();
  if (const json* t = field(snapshot, "t"); t && t->is_number()) out["t"] = *t;
  if (const json* cycle = field(snapshot, "cycle"); cycle && cycle->is_number_integer()) out["cycle"] = *cycle;
  if (const json* task = field(snapshot, "task"); task && task->is_string()) out["task"] = *task;
  if (const json* complete = field(snapshot, "complete"); complete && complete->is_boolean()) out["complete"] = *complete;
  if (const json* error = field(snapshot, "error"); error && error->is_string()) out["error"] = *error;
  const json* robot = field(snapshot, "robot");
  if (const json* status = robot ? field(*robot, "status") : nullptr; status && status->is_string())
    out["robot_status"] = *status;
  const json* state = field(snapshot, "state");
  if (const json* phase = state ? field(*state, "current_phase") : nullptr; phase && phase->is_string())
    out["phase"] = *phase;
  if (const json* steps = field(snapshot, "steps"); steps && steps->is_object()) {
    std::size_t completed = 0, in_progress = 0;
    for (const auto& status : *steps) {
      completed += status == "completed";
      in_progress += status == "in_progress";
    }
    out["steps_completed"] = completed;
    out["steps_in_progress"] = in_progress;
    out["steps_total"] = steps->size();
  }
  return out;
}

CellBook::CellBook(CellBookOptions options) : options_(std::move(options)) {}

void CellBook::add(const mqtt::Message& message, Clock::time_point now) {
  const auto where = split_topic(options_.prefix, message.topic);
  if (!where) return;
  const auto& [name, leaf] = *where;
  const json body = json::parse(message.payload, nullptr, false);  // not under the lock the readers take
  std::lock_guard lock(mutex_);
  ++messages_;
  if (leaf == "status" && message.payload.empty()) {  // the retained status was cleared
    if (cells_.erase(name) > 0) spdlog::info("site: cell '{}' forgotten (its retained status was cleared)", name);
    return;
  }
  const auto [it, is_new] = cells_.try_emplace(name);
  Cell& cell = it->second;
  cell.last_message = now;
  if (is_new) spdlog::info("site: cell '{}' seen ({})", name, message.topic);
  std::string reason = body.is_discarded() ? "not JSON"
                       : body.is_object()  ? take(name, cell, leaf, body, now)
                                           : "not a JSON object";
  if (reason.empty()) return;
  reason = message.topic + ": " + reason;
  if (++cell.invalid_count == 1)
    spdlog::warn("site: {} (further malformed messages of cell '{}' are logged at debug)", reason, name);
  else
    spdlog::debug("site: {}", reason);
  cell.last_invalid = std::move(reason);
}

std::string CellBook::take(const std::string& name, Cell& cell, const std::string& leaf, const json& body,
                           Clock::time_point now) {
  if (leaf == "status") {
    const auto state = body.find("state");
    if (state == body.end() || !state->is_string() ||
        std::find(kStates.begin(), kStates.end(), state->get<std::string>()) == kStates.end())
      return "\"state\" must be one of online, running, finished, offline";
    if (cell.state != state->get<std::string>())
      spdlog::info("site: cell '{}' is {}", name, state->get<std::string>());
    cell.state = state->get<std::string>();
    if (cell.state == "offline" && cell.status.is_object())
      cell.status.update(body);  // the will: keep what the run said last
    else
      cell.status = body;
    ++cell.status_count;
  } else if (leaf == "decisions") {
    cell.decisions.push_back(decision_summary(body));
    while (cell.decisions.size() > options_.decisions_kept) cell.decisions.pop_front();
    ++cell.decision_count;
  } else {
    cell.snapshot = snapshot_summary(body);
    cell.last_snapshot = now;
    ++cell.snapshot_count;
  }
  return "";
}

json CellBook::to_json(const std::string& name, const Cell& cell, Clock::time_point now) const {
  const double age = seconds(now - cell.last_message);
  json snapshot = cell.snapshot;
  if (!snapshot.is_null()) snapshot["age_s"] = seconds(now - cell.last_snapshot);
  json decisions = json::array();
  for (const json& d : cell.decisions) decisions.push_back(d);
  return {{"cell", name},
          {"state", cell.state},
          {"stale", cell.state != "finished" && cell.state != "offline" && age > options_.stale_after_s},
          {"age_s", age},
          {"status", cell.status},
          {"counts",
           {{"status", cell.status_count},
            {"decisions", cell.decision_count},
            {"snapshot", cell.snapshot_count},
            {"invalid", cell.invalid_count}}},
          {"last_invalid", cell.last_invalid},
          {"last_decision", cell.decisions.empty() ? json() : cell.decisions.back()},
          {"decisions", std::move(decisions)},
          {"snapshot", std::move(snapshot)}};
}

json CellBook::cells_json(Clock::time_point now) const {
  std::lock_guard lock(mutex_);
  json out = json::array();
  for (const auto& [name, cell] : cells_) out.push_back(to_json(name, cell, now));
  return out;
}

std::optional<json> CellBook::cell_json(const std::string& cell, Clock::time_point now) const {
  std::lock_guard lock(mutex_);
  const auto it = cells_.find(cell);
  if (it == cells_.end()) return std::nullopt;
  return to_json(it->first, it->second, now);
}

std::uint64_t CellBook::messages() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

}  // namespace aura::site
