// aura/model/chat_client.hpp -- POSTs chat requests to an OpenAI-compatible endpoint.
//
// ChatClient sends {base_url}/chat/completions over libcurl (HTTP or HTTPS; proxies per
// EndpointConfig::proxy), with "Authorization: Bearer <key>" when the environment variable
// named by api_key_env is set and non-empty. Each attempt is bounded by timeout_s (whole
// transfer) and connect_timeout_s. 429, 5xx and transport errors (including timeouts) are
// retried up to max_retries times with exponential backoff and deterministic jitter; a
// Retry-After header (seconds) is honoured, capped at backoff_max_s. Other 4xx answers and
// malformed bodies are not retried.
//
// Cancellation: cancel() makes every in-flight call abort within about 50 ms (the transfer
// loop polls the flag; a progress callback checks it too) and every later call fail at once
// with ErrorKind::cancelled; a backoff sleep is interrupted as well. cancel() is final.
//
// Streaming: complete_stream() sends a body with "stream": true and reads the answer as
// server-sent events (chat_stream.hpp), calling on_delta with each piece of content as it
// arrives and returning the assembled answer in the same shape complete() returns. Retries
// and timeouts are the same, with one difference: once a delta has reached on_delta, a cut
// stream is not retried (the caller has seen part of an answer); it is a transport error
// saying how many deltas came before the cut. A stream that ends without "data: [DONE]" or
// carries a malformed chunk is bad_response. A server that ignores "stream" and answers
// with one JSON body is accepted: its content is delivered as one delta.
//
// THREAD: complete() may be called from several threads at once; each call uses its own
// curl handles, the config is immutable and the cancel flag is atomic. The key is read
// from the environment on every call and is never logged or put into an error message.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aura/model/chat_response.hpp"
#include "aura/model/endpoint_config.hpp"

namespace aura::model {

namespace detail {
struct Transfer;  // one HTTP attempt's receive state (chat_client.cpp)
struct Attempt;   // how one HTTP attempt ended (chat_client.cpp)
}

// The delay before retry number `retry` (1-based), for a given config. Deterministic:
// the jitter factor comes from a hash of (jitter_seed, retry). A Retry-After value (in
// seconds) replaces the computed delay; either is capped at backoff_max_s.
std::chrono::milliseconds retry_delay(const EndpointConfig& config, int retry,
                                      std::optional<double> retry_after_s);

// Parses a Retry-After header value given in seconds ("3", "1.5"); std::nullopt for an
// HTTP date or anything else.
std::optional<double> parse_retry_after(const std::string& value);

// A shutdown flag that in-flight calls and backoff sleeps observe.
class Cancellation {
 public:
  void cancel();
  bool cancelled() const;
  // Sleeps for `duration` unless cancelled first; returns false when cancelled.
  bool sleep_for(std::chrono::milliseconds duration) const;

 private:
  std::atomic<bool> cancelled_{false};  // read by libcurl's progress callback, lock-free
  mutable std::mutex mutex_;           // only for waking sleep_for
  mutable std::condition_variable changed_;
};

// Receives each content delta of a streamed answer, in order, on the calling thread. An
// exception it throws aborts the transfer and propagates out of complete_stream.
using DeltaCallback = std::function<void(std::string_view delta)>;

struct CallResult {
  ChatResponse response;  // for a stream: the assembled answer (StreamAssembler::body)
  std::string body_text;  // the response body as received (for a stream: the event-stream text)
  int http_status = 0;
  int attempts = 0;       // HTTP attempts made, >= 1
  double latency_ms = 0;  // from the first attempt's start to the final answer, incl. backoff
  bool streamed = false;              // answered through complete_stream
  std::vector<std::string> deltas;    // the content deltas delivered, in order (streamed)
  std::optional<double> first_delta_ms;  // from the start to the first delta (streamed, when any)
};

class ChatClient {
 public:
  explicit ChatClient(EndpointConfig config);
  ~ChatClient();
  ChatClient(const ChatClient&) = delete;
  ChatClient& operator=(const ChatClient&) = delete;

  // Sends `body` (a complete request body, "model" included) and parses the answer.
  // Throws ModelError: transport, timeout, http_status, bad_response, cancelled.
  CallResult complete(const std::string& body) const;
  // The same for a body with "stream": true; see "Streaming" above. on_delta may be empty.
  CallResult complete_stream(const std::string& body, const DeltaCallback& on_delta) const;

  void cancel();
  bool cancelled() const;

  const EndpointConfig& config() const { return config_; }
  std::string url() const;  // base_url + "/chat/completions"

  // Opens a connection to the endpoint (TCP, and TLS for https, through the configured
  // proxy) without sending a request, bounded by `timeout_s`. nullopt when it connects,
  // else what went wrong. For "is anything listening" checks; it is no health check of
  // the model.
  std::optional<std::string> probe(double timeout_s) const;

 private:
  detail::Attempt attempt_once(const std::string& body, const std::string& key, detail::Transfer& transfer) const;
  CallResult run(const std::string& body, const DeltaCallback* on_delta) const;

  EndpointConfig config_;
  std::shared_ptr<Cancellation> cancellation_;
};

// Replaces every occurrence of `secret` in `text` with "***" (no-op for an empty secret).
std::string redact(std::string text, const std::string& secret);

}  // namespace aura::model
