#include "aura/plugin/errors.hpp"

namespace aura::plugin {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::not_found:
      return "not_found";
    case ErrorCode::not_a_plugin:
      return "not_a_plugin";
    case ErrorCode::abi_major_mismatch:
      return "abi_major_mismatch";
    case ErrorCode::newer_minor:
      return "newer_minor";
    case ErrorCode::missing_function:
      return "missing_function";
    case ErrorCode::invalid_descriptor:
      return "invalid_descriptor";
    case ErrorCode::wrong_kind:
      return "wrong_kind";
    case ErrorCode::duplicate_name:
      return "duplicate_name";
    case ErrorCode::config_invalid:
      return "config_invalid";
    case ErrorCode::create_failed:
      return "create_failed";
    case ErrorCode::call_failed:
      return "call_failed";
  }
  return "unknown";
}

std::string status_name(aura_status status) {
  switch (status) {
    case AURA_OK:
      return "AURA_OK";
    case AURA_ERROR:
      return "AURA_ERROR";
    case AURA_INVALID_ARGUMENT:
      return "AURA_INVALID_ARGUMENT";
    case AURA_NOT_SUPPORTED:
      return "AURA_NOT_SUPPORTED";
    case AURA_NOT_FOUND:
      return "AURA_NOT_FOUND";
    case AURA_BUSY:
      return "AURA_BUSY";
    case AURA_STOPPED:
      return "AURA_STOPPED";
    default:
      return "status " + std::to_string(status);
  }
}

}  // namespace aura::plugin
