// aura/task/overrides.hpp -- `--set key.path=value`: edits of the task profile made on the
// command line, applied to the profile document before it is validated, so an override
// gets exactly the checks the file would.
//
//   workflow_config.loop.rate_hz=15
//   workflow_config.monitors.perception.enabled=false   (array items by "name", "id" or "plugin")
//   workflow_config.monitors.0.priority=80              (or by index)
//   intent.confidence_threshold=0.7
//   sop="Wear gloves first."                            (the value is JSON if it parses, else a string)
//
// The last segment may name a key the object does not have yet (schema validation then
// catches a misspelt one); every other segment must exist.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/json/diagnostic.hpp"

namespace aura::task {

struct Override {
  std::string path;       // dotted, as written
  nlohmann::json value;
  std::string text;       // the whole "key.path=value" as given
};

// Parses "key.path=value"; a Diagnostic (file "--set") when there is no '=' or no key.
std::vector<Override> parse_overrides(const std::vector<std::string>& texts, std::vector<Diagnostic>& out);

// Applies each override to `document`; every path that does not resolve becomes a
// Diagnostic naming the override and the first segment that was not found.
void apply_overrides(nlohmann::json& document, const std::vector<Override>& overrides, std::vector<Diagnostic>& out);

}  // namespace aura::task
