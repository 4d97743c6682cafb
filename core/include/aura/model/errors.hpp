// aura/model/errors.hpp -- the one exception type of the model client.
//
// Every failure of a model call (bad request from a plugin, transport error, HTTP error,
// malformed response, replay miss, cancellation) is a ModelError whose kind says which, so
// a caller can map it (e.g. to a ChatStatus, below) without parsing text. Messages
// name the endpoint and what went wrong; they never contain an API key (the client redacts
// the key from anything it puts into a message).
#pragma once

#include <stdexcept>
#include <string>

namespace aura::model {

enum class ErrorKind {
  invalid_request,   // the request body is not a valid chat request (caller's fault)
  transport,         // connect/send/receive failed (after all retries)
  timeout,           // the endpoint did not answer within timeout_s (after all retries)
  http_status,       // the endpoint answered with a non-2xx status (after retries where retryable)
  bad_response,      // the response is not JSON or lacks choices[0].message.content etc.
  replay_miss,       // replay mode and the cache has no entry for the request
  cache_io,          // the cache directory or a cache file could not be read/written
  cancelled,         // shutdown was requested while (or before) the call ran
  not_configured,    // no endpoint with the requested name
  unreachable,       // the endpoint failed to answer recently; not called until its cooldown ends
};

const char* to_string(ErrorKind kind);

// How a call that must not throw (ModelService::model_chat) ended: ok, or the ErrorKind it
// failed with, coarsened to what a caller can act on. The model area keeps no ABI types;
// the plugin area maps this to an aura_status (aura/plugin/host_services.hpp).
enum class ChatStatus {
  ok,
  invalid_request,  // the request is not JSON or not a valid chat request
  not_configured,   // no endpoint with the requested name
  replay_miss,      // replay mode and the cache has no answer
  cancelled,        // shutdown was requested
  failed,           // anything else (transport, timeout, HTTP status, bad response, cache I/O, unreachable)
};

// The ChatStatus a ModelError of `kind` ends a model_chat call with.
ChatStatus chat_status_for(ErrorKind kind);

class ModelError : public std::runtime_error {
 public:
  ModelError(ErrorKind kind, const std::string& message, int http_status = 0, int attempts = 0)
      : std::runtime_error(message), kind_(kind), http_status_(http_status), attempts_(attempts) {}

  ErrorKind kind() const { return kind_; }
  int http_status() const { return http_status_; }  // 0 when no HTTP answer was involved
  int attempts() const { return attempts_; }        // HTTP attempts made (0 = none)

 private:
  ErrorKind kind_;
  int http_status_;
  int attempts_;
};

}  // namespace aura::model
