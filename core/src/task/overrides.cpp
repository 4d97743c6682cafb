#include "aura/task/overrides.hpp"

#include <algorithm>

namespace aura::task {

namespace {

constexpr const char* kOrigin = "--set";

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  parts.push_back(current);
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() < 9 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// The array element named `key` by index or by its "name", "id" or "plugin".
nlohmann::json* find_item(nlohmann::json& array, const std::string& key) {
  if (is_index(key)) {
    const auto i = std::stoul(key);
    return i < array.size() ? &array[i] : nullptr;
  }
  for (const char* field : {"name", "id", "plugin"}) {
    for (auto& item : array) {
      if (item.is_object() && item.contains(field) && item[field] == key) return &item;
    }
  }
  return nullptr;
}

}  // namespace

std::vector<Override> parse_overrides(const std::vector<std::string>& texts, std::vector<Diagnostic>& out) {
  std::vector<Override> overrides;
  for (const auto& text : texts) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) {
      out.push_back(Diagnostic{kOrigin, "", 0, 0, "found \"" + text + "\", expected key.path=value"});
      continue;
    }
    Override o;
    o.text = text;
    o.path = text.substr(0, eq);
    const std::string value = text.substr(eq + 1);
    o.value = nlohmann::json::parse(value, nullptr, false);
    if (o.value.is_discarded()) o.value = value;
    overrides.push_back(std::move(o));
  }
  return overrides;
}

void apply_overrides(nlohmann::json& document, const std::vector<Override>& overrides, std::vector<Diagnostic>& out) {
  for (const auto& o : overrides) {
    const auto parts = split(o.path);
    nlohmann::json* node = &document;
    std::string walked;
    bool ok = true;
    for (std::size_t i = 0; i + 1 < parts.size() && ok; ++i) {
      const std::string& key = parts[i];
      nlohmann::json* next = nullptr;
      if (node->is_object() && node->contains(key)) next = &(*node)[key];
      else if (node->is_array()) next = find_item(*node, key);
      if (!next) {
        out.push_back(Diagnostic{kOrigin, "", 0, 0,
                                 "\"" + o.text + "\": found no \"" + key + "\"" +
                                     (walked.empty() ? std::string(" at the top of the profile") : " in " + walked) +
                                     ", expected an existing key" + (node->is_array() ? ", index, name or id" : "")});
        ok = false;
        break;
      }
      walked += (walked.empty() ? "" : ".") + key;
      node = next;
    }
    if (!ok) continue;
    const std::string& last = parts.back();
    if (node->is_object()) {
      (*node)[last] = o.value;
    } else if (node->is_array()) {
      if (nlohmann::json* item = find_item(*node, last)) *item = o.value;
      else out.push_back(Diagnostic{kOrigin, "", 0, 0, "\"" + o.text + "\": found no item \"" + last + "\" in " + walked});
    } else {
      out.push_back(Diagnostic{kOrigin, "", 0, 0,
                               "\"" + o.text + "\": " + (walked.empty() ? "the profile" : walked) +
                                   " is not an object or array, expected one to set \"" + last + "\" in"});
    }
  }
}

}  // namespace aura::task
