// aura/model/response_cache.hpp -- the record/replay cache that makes model-driven runs
// reproducible on a machine without the model.
//
// A cache is a directory of files <key>.json. The key is the SHA-256 (hex) of
// "aura-model-cache/1\n" followed by the canonical serialization of the request body as
// sent: compact JSON, object keys sorted, integral floating-point numbers written as
// integers, image data URLs included byte for byte. So the key covers model, messages
// (text and images), response_format, temperature, max_tokens and any other generation
// parameter, and never the API key or the endpoint's URL (the key is not in the body; the
// URL is not hashed). A file holds
//   {"format": "aura-model-cache/1", "key": "<key>", "endpoint": "default",
//    "model": "...", "latency_ms": 812.4,
//    "request": <the body, each data URL replaced by "sha256:<hex of the URL>;bytes=<n>">,
//    "response": <the response body as JSON>,
//    "stream": {"deltas": ["...", ...]}}   (only for a streamed request, "stream": true)
// A streamed answer is stored assembled (as the non-streamed body) with the content deltas
// in the order they arrived; load() checks that the deltas join to the content. Audio
// (input_audio data) is replaced by its hash in "request" like image data URLs.
// and is written atomically (a temporary file in the same directory, then rename).
//
// Modes: off (no cache), record (always call, then store), replay (only the cache; a miss
// is ModelError(replay_miss) naming the key and directory), replay-or-call (the cache on a
// hit, else call and store). THREAD: load/store may run from several threads; two stores
// of one key leave one complete file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::model {

enum class CacheMode { off, record, replay, replay_or_call };

const char* to_string(CacheMode mode);                          // "off", "record", "replay", "replay-or-call"
std::optional<CacheMode> parse_cache_mode(std::string_view text);  // the inverse; nullopt otherwise

// The canonical text that is hashed (see above), without the format prefix.
std::string canonical_json(const nlohmann::json& value);
// The cache key of a request body.
std::string request_key(const nlohmann::json& body);
// The body with every "data:" URL in messages[*].content[*].image_url.url, and every
// messages[*].content[*].input_audio.data, replaced by "sha256:<hex>;bytes=<n>".
nlohmann::json strip_image_payloads(const nlohmann::json& body);

struct CacheEntry {
  std::string key;
  std::string endpoint;
  std::string model;
  double latency_ms = 0;   // latency of the call that was recorded
  nlohmann::json response;  // the response body
  std::optional<std::vector<std::string>> deltas;  // a streamed answer's content deltas
};

class ResponseCache {
 public:
  // Creates `directory` when `mode` can write to it (record, replay-or-call). ModelError
  // (cache_io) when a mode other than off has no directory or it cannot be created.
  ResponseCache(std::filesystem::path directory, CacheMode mode);

  CacheMode mode() const { return mode_; }
  const std::filesystem::path& directory() const { return directory_; }
  std::filesystem::path file_for(const std::string& key) const;

  // The entry for `key`, std::nullopt when there is no file. ModelError(cache_io) for a
  // file that exists but cannot be read or is not a valid entry for this key.
  std::optional<CacheEntry> load(const std::string& key) const;
  // Writes the entry (request stored with image payloads stripped). ModelError(cache_io).
  void store(const nlohmann::json& request_body, const CacheEntry& entry) const;

 private:
  std::filesystem::path directory_;
  CacheMode mode_;
};

}  // namespace aura::model
