// aura/plugin/errors.hpp -- what goes wrong when loading, configuring or calling a plugin.
//
// Every failure is a PluginError with a Code (for programs) and a message a user can act
// on (for people): which plugin, which file, which versions, what to do. The messages are
// part of the contract and asserted verbatim by tests/unit/plugin.
#pragma once

#include <stdexcept>
#include <string>

#include <aura/plugin.h>

namespace aura::plugin {

enum class ErrorCode {
  not_found,           // no aura_<name>.so in any search directory
  not_a_plugin,        // cannot be loaded, or exports no entry, or the entry returned NULL
  abi_major_mismatch,  // built for another ABI major
  newer_minor,         // built for a newer ABI minor than this host
  missing_function,    // a required field of the descriptor or kind table is absent
  invalid_descriptor,  // bad kind, name, schema text, or table for another kind
  wrong_kind,          // a monitor named where an executor is needed, ...
  duplicate_name,      // two plugins with one name
  config_invalid,      // the task's config does not satisfy the plugin's schema
  create_failed,       // the plugin's create returned an error
  call_failed,         // a call into an instance returned an error
};

const char* to_string(ErrorCode code);

class PluginError : public std::runtime_error {
 public:
  PluginError(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

// "AURA_OK", "AURA_ERROR", ... ("status 42" for unknown values).
std::string status_name(aura_status status);

}  // namespace aura::plugin
