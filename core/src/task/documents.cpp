// Reading task files: JSON with line:column syntax errors, YAML converted to JSON with a
// map from JSON pointer to source position.
#include "documents.hpp"
#include "aura/json/parse.hpp"
#include "aura/json/pointer.hpp"

#include <charconv>
#include <cstdint>
#include <cmath>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

namespace aura::task::detail {

Diagnostic Document::at(const std::string& pointer, std::string message) const {
  Diagnostic d;
  d.file = file;
  d.pointer = pointer;
  d.message = std::move(message);
  if (yaml) {
    // The closest enclosing node that has a position.
    std::string p = pointer;
    while (true) {
      auto it = positions.find(p);
      if (it != positions.end()) {
        d.line = it->second.first;
        d.column = it->second.second;
        break;
      }
      if (p.empty()) break;
      p = p.substr(0, p.rfind('/'));
    }
  }
  return d;
}

std::string child(const std::string& pointer, std::string_view key) { return json::child_pointer(pointer, key); }
std::string child(const std::string& pointer, std::size_t index) { return json::child_pointer(pointer, index); }

std::optional<Document> parse_json_document(std::string_view text, const std::string& file,
                                            std::vector<Diagnostic>& out) {
  Document document;
  document.file = file;
  auto parsed = aura::json::parse_text(text, file, out);
  if (!parsed) return std::nullopt;
  document.json = std::move(*parsed);
  return document;
}

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// [-+]?[0-9]+
bool is_integer_text(std::string_view t) {
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  if (i == t.size()) return false;
  for (; i < t.size(); ++i)
    if (!is_digit(t[i])) return false;
  return true;
}

// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
bool is_number_text(std::string_view t) {
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  std::size_t digits = 0;
  while (i < t.size() && is_digit(t[i])) ++i, ++digits;
  if (i < t.size() && t[i] == '.') {
    ++i;
    std::size_t fraction = 0;
    while (i < t.size() && is_digit(t[i])) ++i, ++fraction;
    if (digits == 0 && fraction == 0) return false;
  } else if (digits == 0) {
    return false;
  }
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) ++i;
    std::size_t exponent = 0;
    while (i < t.size() && is_digit(t[i])) ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == t.size();
}

std::optional<nlohmann::json> plain_scalar(const std::string& text) {
  if (text == "true" || text == "True" || text == "TRUE") return nlohmann::json(true);
  if (text == "false" || text == "False" || text == "FALSE") return nlohmann::json(false);
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL") return nlohmann::json(nullptr);
  if (is_integer_text(text)) {
    std::int64_t v = 0;
    const char* first = text.data() + (text[0] == '+' ? 1 : 0);
    auto result = std::from_chars(first, text.data() + text.size(), v);
    if (result.ec == std::errc()) return nlohmann::json(v);
  }
  if (is_number_text(text)) {
    double v = 0;
    const char* first = text.data() + (text[0] == '+' ? 1 : 0);
    auto result = std::from_chars(first, text.data() + text.size(), v);
    if (result.ec == std::errc() && std::isfinite(v)) return nlohmann::json(v);
  }
  return std::nullopt;
}

constexpr int kMaxYamlDepth = 64;
// Values of one YAML document after aliases are expanded (a profile has a few hundred).
constexpr std::size_t kMaxYamlValues = 100000;

// Strict UTF-8 (no overlongs, no surrogates): JSON text must be UTF-8, and YAML input is
// not checked by yaml-cpp.
bool is_utf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (length == 0 || i + length > text.size()) return false;
    std::uint32_t code = length == 1 ? c : length == 2 ? (c & 0x1F) : length == 3 ? (c & 0x0F) : (c & 0x07);
    for (std::size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next >> 6) != 0x2) return false;
      code = (code << 6) | (next & 0x3F);
    }
    if ((length == 2 && code < 0x80) || (length == 3 && code < 0x800) || (length == 4 && (code < 0x10000 || code > 0x10FFFF)) ||
        (code >= 0xD800 && code <= 0xDFFF))
      return false;
    i += length;
  }
  return true;
}

// `budget`: values still allowed. An alias is expanded wherever it is used, so a few lines
// of nested aliases ("a billion laughs") would otherwise expand to gigabytes.
nlohmann::json convert(const YAML::Node& node, const std::string& pointer, Document& document,
                       std::vector<Diagnostic>& out, int depth, std::size_t& budget) {
  if (budget == 0) return nullptr;
  if (--budget == 0) {
    out.push_back(document.at(pointer, "found more than " + std::to_string(kMaxYamlValues) +
                                           " values (aliases count each time they are used), expected a smaller document"));
    return nullptr;
  }
  const YAML::Mark mark = node.Mark();
  if (mark.line >= 0) document.positions.emplace(pointer, std::make_pair(mark.line + 1, mark.column + 1));
  if (depth > kMaxYamlDepth) {
    out.push_back(document.at(pointer, "found nesting deeper than " + std::to_string(kMaxYamlDepth) + " levels, expected a flatter document"));
    return nullptr;
  }
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Scalar: {
      const std::string& text = node.Scalar();
      if (!is_utf8(text)) {
        out.push_back(document.at(pointer, "found a string that is not valid UTF-8, expected UTF-8 text"));
        return nullptr;
      }
      if (node.Tag() == "!") return text;  // quoted
      if (auto typed = plain_scalar(text)) return *typed;
      return text;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json array = nlohmann::json::array();
      std::size_t index = 0;
      for (const auto& item : node) array.push_back(convert(item, child(pointer, index++), document, out, depth + 1, budget));
      return array;
    }
    case YAML::NodeType::Map: {
      nlohmann::json object = nlohmann::json::object();
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) {
          const YAML::Mark key_mark = entry.first.Mark();
          out.push_back(Diagnostic{document.file, pointer, key_mark.line + 1, key_mark.column + 1,
                                   "found a non-scalar mapping key, expected a field name"});
          continue;
        }
        const std::string key = entry.first.Scalar();
        if (!is_utf8(key)) {
          const YAML::Mark key_mark = entry.first.Mark();
          out.push_back(Diagnostic{document.file, pointer, key_mark.line + 1, key_mark.column + 1,
                                   "found a field name that is not valid UTF-8, expected UTF-8 text"});
          continue;
        }
        const std::string at = child(pointer, key);
        if (object.contains(key)) {
          const YAML::Mark key_mark = entry.first.Mark();
          out.push_back(Diagnostic{document.file, at, key_mark.line + 1, key_mark.column + 1,
                                   "found the field \"" + key + "\" a second time, expected each field once"});
          continue;
        }
        object[key] = convert(entry.second, at, document, out, depth + 1, budget);
        const YAML::Mark key_mark = entry.first.Mark();
        if (key_mark.line >= 0) document.positions[at] = {key_mark.line + 1, key_mark.column + 1};
      }
      return object;
    }
  }
  return nullptr;
}

}  // namespace

std::optional<Document> parse_yaml_document(std::string_view text, const std::string& file,
                                            std::vector<Diagnostic>& out) {
  Document document;
  document.file = file;
  document.yaml = true;
  if (text.size() > aura::json::ParseLimits{}.max_bytes) {
    out.push_back(Diagnostic{file, "", 0, 0, "the text is " + std::to_string(text.size()) + " bytes, more than the limit of " +
                                                 std::to_string(aura::json::ParseLimits{}.max_bytes) + " bytes"});
    return std::nullopt;
  }
  // yaml-cpp recurses per flow level; refuse absurd nesting before it does.
  int depth = 0, line = 1, column = 0;
  for (char c : text) {
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxYamlDepth) {
        out.push_back(Diagnostic{file, "", line, column, "found flow nesting deeper than " + std::to_string(kMaxYamlDepth) + " levels, expected a flatter document"});
        return std::nullopt;
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp says "bad file" when its own recursion guard trips (block nesting).
    out.push_back(Diagnostic{file, "", e.mark.line + 1, e.mark.column + 1,
                             "found nesting deeper than " + std::to_string(kMaxYamlDepth) +
                                 " levels, expected a flatter document"});
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    out.push_back(Diagnostic{file, "", e.mark.line + 1, e.mark.column + 1, "invalid YAML: " + e.msg + ", expected well-formed YAML (check the indentation and quoting)"});
    return std::nullopt;
  }
  const std::size_t before = out.size();
  std::size_t budget = kMaxYamlValues + 1;
  document.json = convert(root, "", document, out, 0, budget);
  if (out.size() != before) return std::nullopt;
  return document;
}

}  // namespace aura::task::detail
