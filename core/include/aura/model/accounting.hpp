// aura/model/accounting.hpp -- one record per model call: who, what, how long, how many tokens.
//
// ModelService records every call, cached answers and failures included, in memory and,
// when a path is given, as one JSON line per call appended to that file (flushed per line):
//   {"seq":3,"endpoint":"default","model":"qwen2.5-vl","request_hash":"<sha256>",
//    "status":"ok","http_status":200,"attempts":2,"cached":false,"latency_ms":812.4,
//    "recorded_latency_ms":null,"prompt_tokens":1204,"completion_tokens":88,
//    "total_tokens":1292,"error":"","streamed":false,"deltas":0,"first_delta_ms":null}
// "status" is "ok" or the ErrorKind name ("timeout", "replay_miss", ...). No key, no
// request or response text is recorded. THREAD: record() and the readers may be used from
// several threads; records keep the order in which record() was called.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/model/chat_response.hpp"

namespace aura::model {

struct CallRecord {
  std::uint64_t seq = 0;  // assigned by Accounting::record, from 1
  std::string endpoint;
  std::string model;
  std::string request_hash;  // the cache key of the request
  std::string status = "ok";
  int http_status = 0;
  int attempts = 0;     // 0 for an answer from the cache
  bool cached = false;  // answered from the record/replay cache
  double latency_ms = 0;
  std::optional<double> recorded_latency_ms;  // a cached answer: the latency when it was recorded
  Usage usage;
  std::string error;  // the error message for a failed call (keys redacted)
  bool streamed = false;   // the request had "stream": true
  std::size_t deltas = 0;  // content deltas delivered (streamed; from the cache too)
  std::optional<double> first_delta_ms;  // a streamed call: time to its first delta (null from the cache)
};

nlohmann::json to_json(const CallRecord& record);

struct AccountingTotals {
  std::uint64_t calls = 0;
  std::uint64_t cached = 0;
  std::uint64_t failed = 0;
  long long prompt_tokens = 0;
  long long completion_tokens = 0;
  long long total_tokens = 0;
  double latency_ms = 0;  // sum over the calls
};

class Accounting {
 public:
  // `jsonl_path` empty: in memory only. Otherwise the file is opened for appending (its
  // directory is created); ModelError(cache_io) when that fails.
  explicit Accounting(std::filesystem::path jsonl_path = {});

  // Stores the record (assigning its seq) and returns the seq.
  std::uint64_t record(CallRecord record);
  std::vector<CallRecord> records() const;
  AccountingTotals totals() const;

 private:
  mutable std::mutex mutex_;
  std::vector<CallRecord> records_;
  std::filesystem::path jsonl_path_;
  std::ofstream jsonl_;
};

}  // namespace aura::model
