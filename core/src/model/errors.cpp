#include "aura/model/errors.hpp"

namespace aura::model {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_request: return "invalid_request";
    case ErrorKind::transport: return "transport";
    case ErrorKind::timeout: return "timeout";
    case ErrorKind::http_status: return "http_status";
    case ErrorKind::bad_response: return "bad_response";
    case ErrorKind::replay_miss: return "replay_miss";
    case ErrorKind::cache_io: return "cache_io";
    case ErrorKind::cancelled: return "cancelled";
    case ErrorKind::not_configured: return "not_configured";
    case ErrorKind::unreachable: return "unreachable";
  }
  return "unknown";
}

ChatStatus chat_status_for(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_request: return ChatStatus::invalid_request;
    case ErrorKind::not_configured: return ChatStatus::not_configured;
    case ErrorKind::replay_miss: return ChatStatus::replay_miss;
    case ErrorKind::cancelled: return ChatStatus::cancelled;
    default: return ChatStatus::failed;
  }
}

}  // namespace aura::model
