// Typed reads of an instance's config and run description (see host_values.hpp).
#include "aura/plugin/host_values.hpp"

#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace aura::plugin {
namespace {

// The schema's "default" for `pointer`, found through "properties" along its tokens.
const nlohmann::json* schema_default(const nlohmann::json& schema, const nlohmann::json::json_pointer& pointer) {
  const nlohmann::json* node = &schema;
  std::vector<std::string> tokens;
  for (nlohmann::json::json_pointer p = pointer; !p.empty(); p.pop_back()) tokens.insert(tokens.begin(), p.back());
  for (const std::string& token : tokens) {
    if (!node->is_object()) return nullptr;
    const auto properties = node->find("properties");
    if (properties == node->end() || !properties->is_object()) return nullptr;
    const auto child = properties->find(token);
    if (child == properties->end()) return nullptr;
    node = &*child;
  }
  if (!node->is_object()) return nullptr;
  const auto value = node->find("default");
  return value == node->end() ? nullptr : &*value;
}

// The value at `json_pointer` in `document`, or its schema default: AURA_OK with the value,
// AURA_NOT_FOUND, AURA_INVALID_ARGUMENT (a malformed pointer) or AURA_NOT_SUPPORTED.
aura_status lookup(const ValueSource& source, aura_document document, const char* json_pointer,
                   nlohmann::json& out) {
  if (json_pointer == nullptr) return AURA_INVALID_ARGUMENT;
  std::optional<nlohmann::json::json_pointer> pointer;
  try {
    pointer.emplace(json_pointer);
  } catch (const nlohmann::json::exception&) {
    return AURA_INVALID_ARGUMENT;
  }
  nlohmann::json parsed;
  const nlohmann::json* doc = &parsed;
  const nlohmann::json* schema = nullptr;
  if (document == AURA_DOCUMENT_CONFIG) {
    doc = &source.config;
    schema = &source.schema;
  } else if (document == AURA_DOCUMENT_TASK) {
    parsed = nlohmann::json::parse(source.services.read_task(), nullptr, /*allow_exceptions=*/false);
  } else if (document == AURA_DOCUMENT_RUN) {
    parsed = nlohmann::json::parse(source.services.read_run(), nullptr, /*allow_exceptions=*/false);
  } else {
    return AURA_NOT_SUPPORTED;
  }
  if (doc->contains(*pointer)) {
    out = doc->at(*pointer);
    return AURA_OK;
  }
  if (const nlohmann::json* fallback = schema ? schema_default(*schema, *pointer) : nullptr) {
    out = *fallback;
    return AURA_OK;
  }
  return AURA_NOT_FOUND;
}

template <class Take>
aura_status read_value(const ValueSource& source, aura_document document, const char* json_pointer, Take&& take) noexcept {
  try {
    nlohmann::json value;
    const aura_status status = lookup(source, document, json_pointer, value);
    return status == AURA_OK ? take(value) : status;
  } catch (...) {
    return AURA_ERROR;
  }
}

}  // namespace

aura_status get_string(const ValueSource& source, aura_document document, const char* json_pointer, char* buffer,
                       std::size_t capacity, std::size_t* length) noexcept {
  return read_value(source, document, json_pointer, [&](const nlohmann::json& value) {
    if (!value.is_string()) return AURA_INVALID_ARGUMENT;
    const auto& text = value.get_ref<const std::string&>();
    if (length) *length = text.size();
    if (buffer == nullptr || capacity <= text.size()) {
      if (buffer != nullptr && capacity > 0) buffer[0] = '\0';
      return AURA_INVALID_ARGUMENT;
    }
    std::memcpy(buffer, text.data(), text.size());
    buffer[text.size()] = '\0';
    return AURA_OK;
  });
}

aura_status get_number(const ValueSource& source, aura_document document, const char* json_pointer,
                       double* out) noexcept {
  return read_value(source, document, json_pointer, [&](const nlohmann::json& value) {
    if (!value.is_number() || out == nullptr) return AURA_INVALID_ARGUMENT;
    *out = value.get<double>();
    return AURA_OK;
  });
}

aura_status get_bool(const ValueSource& source, aura_document document, const char* json_pointer,
                     std::int32_t* out) noexcept {
  return read_value(source, document, json_pointer, [&](const nlohmann::json& value) {
    if (!value.is_boolean() || out == nullptr) return AURA_INVALID_ARGUMENT;
    *out = value.get<bool>() ? 1 : 0;
    return AURA_OK;
  });
}

}  // namespace aura::plugin
