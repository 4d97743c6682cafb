// Fuzzes the endpoint-config parser on any JSON: it returns a config whose fields are in
// range or throws DiagnosticError, and a parsed config survives to_json -> parse unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "aura/model/endpoint_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json value = nlohmann::json::parse(data, data + size, nullptr, false);
  if (value.is_discarded()) return 0;
  try {
    const auto endpoints = aura::model::parse_model_endpoints(value, "fuzz.json", "/model_endpoints");
    for (const auto& [name, config] : endpoints) {
      if (config.timeout_s <= 0 || config.max_retries < 0 || config.image_jpeg_quality < 1 ||
          config.image_jpeg_quality > 100 || config.base_url.empty() || config.model.empty())
        std::abort();
      const auto again = aura::model::parse_endpoint_config(aura::model::to_json(config), name, "fuzz.json", "/x");
      if (aura::model::to_json(again) != aura::model::to_json(config)) std::abort();
    }
  } catch (const aura::DiagnosticError& error) {
    if (error.diagnostics().empty()) std::abort();
  }
  return 0;
}
