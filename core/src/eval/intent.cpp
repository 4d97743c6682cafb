#include "aura/eval/intent.hpp"

#include <array>
#include <map>
#include <set>
#include <stdexcept>

#include "json_fields.hpp"

namespace aura::eval {

namespace {
const std::set<std::string> kStatuses = {"completed", "in_progress", "pending"};
}

std::vector<IntentRecord> parse_intent_log(const std::string& text, const std::string& file) {
  std::vector<Diagnostic> out;
  std::vector<IntentRecord> records;
  for_each_json_line(text, file, out, [&](int line, const nlohmann::json& object) {
    IntentRecord record;
    bool ok = read_number(object, "t", file, "", record.t, out, line);
    if (ok && record.t < 0.0) {
      out.push_back({file, "/t", line, 0, "found " + format_seconds(record.t) + ", expected a time >= 0"});
      ok = false;
    }
    ok = read_string(object, "current_action", file, "", record.current_action, out, line) && ok;
    ok = read_string(object, "next_action", file, "", record.next_action, out, line) && ok;
    const auto steps = object.find("steps");
    if (steps == object.end() || !steps->is_object()) {
      out.push_back({file, "/steps", line, 0,
                     steps == object.end() ? std::string("missing, expected an object step -> status")
                                           : "found " + json_kind(*steps) + ", expected an object step -> status"});
      ok = false;
    } else {
      for (const auto& [step, status] : steps->items()) {
        if (!status.is_string() || !kStatuses.contains(status.get<std::string>())) {
          out.push_back({file, "/steps/" + step, line, 0,
                         "found " + json_kind(status) + ", expected \"completed\", \"in_progress\" or \"pending\""});
          ok = false;
          continue;
        }
        record.steps[step] = status.get<std::string>();
      }
    }
    const auto state = object.find("state");
    if (state == object.end() || !state->is_object()) {
      out.push_back({file, "/state", line, 0,
                     state == object.end() ? std::string("missing, expected an object (may be {})")
                                           : "found " + json_kind(*state) + ", expected an object"});
      ok = false;
    } else {
      record.state = *state;
    }
    if (ok) records.push_back(std::move(record));
  });
  if (!out.empty()) throw DiagnosticError(std::move(out));
  return records;
}

IntentGroundTruth intent_ground_truth(const Annotations& annotations, double t) {
  IntentGroundTruth truth;
  double current_start = -1.0;
  double next_start = 0.0;
  truth.current_action = kIdleAction;
  truth.next_action = kNoNextAction;
  for (const auto& step : annotations.steps) {
    if (t >= step.end) {
      truth.steps[step.step] = "completed";
    } else if (t >= step.start) {
      truth.steps[step.step] = "in_progress";
      if (step.start > current_start) {
        current_start = step.start;
        truth.current_action = step.step;
      }
    } else {
      truth.steps[step.step] = "pending";
      if (truth.next_action == kNoNextAction || step.start < next_start) {
        next_start = step.start;
        truth.next_action = step.step;
      }
    }
  }
  for (const auto& frame : annotations.state_keyframes) {
    if (frame.t > t) continue;
    for (const auto& [key, value] : frame.state.items()) truth.state[key] = value;
  }
  return truth;
}

double macro_f1(const std::vector<std::string>& truth, const std::vector<std::string>& predicted) {
  if (truth.size() != predicted.size()) throw std::invalid_argument("macro_f1: sequences differ in length");
  // Per label: tp, fp, fn. An empty predicted label means "no answer": a miss, never a class.
  std::map<std::string, std::array<int, 3>> counts;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == predicted[i]) {
      ++counts[truth[i]][0];
      continue;
    }
    ++counts[truth[i]][2];
    if (!predicted[i].empty()) ++counts[predicted[i]][1];
  }
  if (counts.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& [label, c] : counts) {
    const int denominator = 2 * c[0] + c[1] + c[2];
    sum += denominator == 0 ? 0.0 : 2.0 * c[0] / denominator;
  }
  return sum / static_cast<double>(counts.size());
}

namespace {
double accuracy(const std::vector<std::string>& truth, const std::vector<std::string>& predicted) {
  if (truth.empty()) return 0.0;
  std::size_t same = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) same += truth[i] == predicted[i] ? 1 : 0;
  return static_cast<double>(same) / static_cast<double>(truth.size());
}
}  // namespace

IntentMetrics score_intent(const Annotations& annotations, const std::vector<IntentRecord>& records) {
  if (records.empty()) throw std::invalid_argument("no intent records to score");
  std::vector<std::string> status_truth, status_pred, current_truth, current_pred, next_truth, next_pred;
  std::size_t state_same = 0;
  IntentMetrics metrics;
  metrics.records = records.size();
  for (const auto& record : records) {
    const IntentGroundTruth truth = intent_ground_truth(annotations, record.t);
    for (const auto& step : annotations.steps) {
      status_truth.push_back(truth.steps.at(step.step));
      const auto it = record.steps.find(step.step);
      status_pred.push_back(it == record.steps.end() ? std::string() : it->second);
      metrics.per_step_accuracy[step.step] += status_truth.back() == status_pred.back() ? 1.0 : 0.0;
    }
    current_truth.push_back(truth.current_action);
    current_pred.push_back(record.current_action);
    next_truth.push_back(truth.next_action);
    next_pred.push_back(record.next_action);
    for (const auto& [key, value] : truth.state.items()) {
      ++metrics.state_pairs;
      const auto it = record.state.find(key);
      if (it != record.state.end() && *it == value) ++state_same;
    }
  }
  metrics.step_status_accuracy = accuracy(status_truth, status_pred);
  for (auto& [step, correct] : metrics.per_step_accuracy) correct /= static_cast<double>(records.size());
  metrics.step_status_macro_f1 = macro_f1(status_truth, status_pred);
  metrics.current_action_accuracy = accuracy(current_truth, current_pred);
  metrics.current_action_macro_f1 = macro_f1(current_truth, current_pred);
  metrics.next_action_accuracy = accuracy(next_truth, next_pred);
  metrics.next_action_macro_f1 = macro_f1(next_truth, next_pred);
  metrics.state_accuracy =
      metrics.state_pairs == 0 ? 0.0 : static_cast<double>(state_same) / static_cast<double>(metrics.state_pairs);
  metrics.combined_f1 =
      (metrics.step_status_macro_f1 + metrics.current_action_macro_f1 + metrics.next_action_macro_f1) / 3.0;
  return metrics;
}

}  // namespace aura::eval
