// auraplug/intent/prompt.hpp -- the intent monitor's prompt: a text template with {{name}}
// placeholders, rendered once per call. Placeholders:
//   {{task}} task name      {{sop}} the profile's SOP text
//   {{steps}} one line per DAG step: id, phase, description, dependencies, visual cues
//   {{state_schema}} one line per state variable: name, type (values, bounds), description
//   {{previous_state}} the previous belief as JSON, or a sentence saying there is none
//   {{perception}} object locations from the world model (include_perception), or ""
//   {{frames}} how many frames follow and their times
// A template naming any other placeholder is refused (check_template).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "auraplug/support/task_model.hpp"

namespace aura::intent {

// The built-in template, used when the task has no prompts/intent.md.
extern const char* const kDefaultPrompt;

// Problems of a template: unknown or unterminated placeholders ("line 3: unknown
// placeholder {{foo}}; known: ..."). Empty when fine.
std::vector<std::string> check_template(const std::string& text);

// Replaces every placeholder with its value (all of them must be in `values`).
std::string render(const std::string& text, const std::map<std::string, std::string>& values);

std::string describe_steps(const support::TaskModel& task);
std::string describe_state_schema(const support::TaskModel& task);

}  // namespace aura::intent
