// aura/plugin/host_values.hpp -- the host side of aura_host_api.get_string / get_number /
// get_bool (ABI 1.4): typed reads of one value of a JSON document the host holds for an
// instance, so that a plain C plugin needs no JSON parser (plugin.h documents the contract).
//
// OWNERSHIP: a ValueSource borrows the instance's config, its plugin's schema and the
// host services; they outlive the instance's host context that holds it.
// THREAD: the functions only read; any thread, as HostServices is thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

#include <aura/plugin.h>

#include "aura/plugin/host_services.hpp"

namespace aura::plugin {

struct ValueSource {
  const nlohmann::json& config;  // as given to create
  const nlohmann::json& schema;  // the plugin's config_schema: "default"s fill what config leaves out
  HostServices& services;        // read_task / read_run for AURA_DOCUMENT_TASK / _RUN
};

// Never throw: every failure is a status (plugin.h).
aura_status get_string(const ValueSource& source, aura_document document, const char* json_pointer, char* buffer,
                       std::size_t capacity, std::size_t* length) noexcept;
aura_status get_number(const ValueSource& source, aura_document document, const char* json_pointer,
                       double* out) noexcept;
aura_status get_bool(const ValueSource& source, aura_document document, const char* json_pointer,
                     std::int32_t* out) noexcept;

}  // namespace aura::plugin
