#include "json_fields.hpp"
#include "aura/json/parse.hpp"

#include <cmath>

#include "aura/eval/track.hpp"

namespace aura::eval {

std::string json_kind(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return std::string("boolean ") + (value.get<bool>() ? "true" : "false");
    case nlohmann::json::value_t::string: {
      std::string text = value.get<std::string>();
      if (text.size() > 40) text = text.substr(0, 40) + "...";
      return "string " + nlohmann::json(text).dump();
    }
    case nlohmann::json::value_t::array: return "array";
    case nlohmann::json::value_t::object: return "object";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "number " + value.dump();
    default: return "unsupported value";
  }
}

bool read_number(const nlohmann::json& object, const std::string& key, const std::string& file,
                 const std::string& pointer, double& value, std::vector<Diagnostic>& out, int line) {
  const std::string at = pointer + "/" + key;
  const auto it = object.find(key);
  if (it == object.end()) {
    out.push_back({file, at, line, 0, "missing, expected a number"});
    return false;
  }
  if (!it->is_number()) {
    out.push_back({file, at, line, 0, "found " + json_kind(*it) + ", expected a number"});
    return false;
  }
  value = it->get<double>();
  if (!std::isfinite(value)) {
    out.push_back({file, at, line, 0, "found " + format_seconds(value) + ", expected a finite number"});
    return false;
  }
  return true;
}

bool read_string(const nlohmann::json& object, const std::string& key, const std::string& file,
                 const std::string& pointer, std::string& value, std::vector<Diagnostic>& out, int line) {
  const std::string at = pointer + "/" + key;
  const auto it = object.find(key);
  if (it == object.end()) {
    out.push_back({file, at, line, 0, "missing, expected a string"});
    return false;
  }
  if (!it->is_string()) {
    out.push_back({file, at, line, 0, "found " + json_kind(*it) + ", expected a string"});
    return false;
  }
  value = it->get<std::string>();
  return true;
}

void for_each_json_line(const std::string& text, const std::string& file, std::vector<Diagnostic>& out,
                        const std::function<void(int, const nlohmann::json&)>& visit) {
  std::size_t begin = 0;
  int line = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line;
    const std::string content = text.substr(begin, end - begin);
    begin = end + 1;
    if (content.find_first_not_of(" \t\r") == std::string::npos) {
      if (end == text.size()) break;
      continue;
    }
    auto parsed = aura::json::parse_text(content, file, out);
    if (!parsed) {
      out.back().line = line;  // parsed alone, the content is always "line 1"
      continue;
    }
    const nlohmann::json& value = *parsed;
    if (!value.is_object()) {
      out.push_back({file, "", line, 0, "found " + json_kind(value) + ", expected one JSON object per line"});
      continue;
    }
    visit(line, value);
    if (end == text.size()) break;
  }
}

}  // namespace aura::eval
