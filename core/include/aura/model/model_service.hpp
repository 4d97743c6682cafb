// aura/model/model_service.hpp -- what the host exposes to plugins as host->model_chat.
//
// A plugin sends an OpenAI-style request body (messages, optional response_format, and any
// generation parameter). The service
//   1. checks its shape (ModelError(invalid_request) naming the JSON pointer),
//   2. picks the endpoint: the request's optional "x-aura-endpoint" (removed before
//      sending), else "default", else the only endpoint configured,
//   3. sets "model" from the endpoint (always: the integrator, not the plugin, chooses the
//      model) and "temperature" / "max_tokens" from it when the request has none,
//   4. goes through the record/replay cache (ResponseCache, keyed by request_key of the
//      body as sent) and the ChatClient,
//   5. records a CallRecord in its Accounting, and returns the response body as JSON.
// A record-then-replay of the same request returns an identical response body.
//
// A request with "stream": true is streamed (ChatClient::complete_stream): chat() passes
// each content delta to on_delta as it arrives and returns the assembled answer as the
// response body; a replay from the cache delivers the recorded deltas in the same order.
// model_chat (the C ABI) has no per-delta callback: a plugin gets the assembled answer.
// Content parts may be text, image_url or input_audio ({"data": base64, "format": "wav"}).
//
// An endpoint whose call ended in a transport error or a timeout (after its retries) is
// marked unreachable for its unreachable_cooldown_s: calls to it then fail at once with
// ErrorKind::unreachable (logged once when it goes down, not per call), and the first call
// after the cooldown tries it again. Cache replays are answered either way.
//
// THREAD: chat() and model_chat() may be called from several threads at once. shutdown()
// cancels in-flight calls (they end with ErrorKind::cancelled) and refuses later ones.
#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/model/accounting.hpp"
#include "aura/model/chat_client.hpp"
#include "aura/model/endpoint_config.hpp"
#include "aura/model/errors.hpp"
#include "aura/model/response_cache.hpp"

namespace aura::model {

struct ModelServiceOptions {
  CacheMode cache_mode = CacheMode::off;
  std::filesystem::path cache_dir;         // required unless cache_mode is off
  std::filesystem::path accounting_jsonl;  // empty: accounting in memory only
};

struct ChatOutcome {
  nlohmann::json response;  // the response body
  CallRecord record;        // as stored in the accounting
};

class ModelService {
 public:
  // ModelError(cache_io) when the cache directory or accounting file cannot be used.
  ModelService(std::map<std::string, EndpointConfig> endpoints, ModelServiceOptions options);
  ~ModelService();
  ModelService(const ModelService&) = delete;
  ModelService& operator=(const ModelService&) = delete;

  // The body that would be sent for `request` to `endpoint` (steps 1 and 3 above).
  nlohmann::json prepare(const nlohmann::json& request, const EndpointConfig& endpoint) const;

  // Steps 1-5. Throws ModelError; failures are recorded in the accounting first.
  ChatOutcome chat(const nlohmann::json& request);
  // The same, with on_delta called for each content delta of a streamed request (it may be
  // empty; it is not called for a request without "stream": true).
  ChatOutcome chat(const nlohmann::json& request, const DeltaCallback& on_delta);

  // The HostServices::model_chat shape: parses `request_json`, calls chat(), writes the
  // response body text into `response`. Never throws. Errors are logged (with the
  // instance name) and answered as their ChatStatus (chat_status_for; invalid JSON is
  // invalid_request); the plugin area maps that to the ABI's aura_status.
  ChatStatus model_chat(const std::string& instance, std::string_view request_json, std::string& response) noexcept;

  void shutdown();

  const Accounting& accounting() const { return accounting_; }
  const ResponseCache& cache() const { return cache_; }
  const std::map<std::string, EndpointConfig>& endpoints() const { return endpoints_; }

 private:
  const EndpointConfig& select_endpoint(const nlohmann::json& request) const;
  // ModelError(unreachable) while `endpoint` is in its cooldown.
  void check_reachable(const EndpointConfig& endpoint) const;
  // Starts the cooldown after `error` when it is a transport error or a timeout; ends it
  // after a success (error == nullptr).
  void note_outcome(const EndpointConfig& endpoint, const ModelError* error);

  struct Unreachable {
    std::chrono::steady_clock::time_point until;
    std::string cause;  // the error that started the cooldown
  };
  mutable std::mutex unreachable_mutex_;
  std::map<std::string, Unreachable> unreachable_;  // endpoint name -> its cooldown

  std::map<std::string, EndpointConfig> endpoints_;
  std::map<std::string, std::unique_ptr<ChatClient>> clients_;
  ResponseCache cache_;
  Accounting accounting_;
};

}  // namespace aura::model
