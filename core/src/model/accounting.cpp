#include "aura/model/accounting.hpp"

#include "aura/model/errors.hpp"

namespace aura::model {

nlohmann::json to_json(const CallRecord& record) {
  return nlohmann::json{
      {"seq", record.seq},
      {"endpoint", record.endpoint},
      {"model", record.model},
      {"request_hash", record.request_hash},
      {"status", record.status},
      {"http_status", record.http_status},
      {"attempts", record.attempts},
      {"cached", record.cached},
      {"latency_ms", record.latency_ms},
      {"recorded_latency_ms", record.recorded_latency_ms ? nlohmann::json(*record.recorded_latency_ms) : nlohmann::json()},
      {"prompt_tokens", record.usage.prompt_tokens},
      {"completion_tokens", record.usage.completion_tokens},
      {"total_tokens", record.usage.total_tokens},
      {"error", record.error},
      {"streamed", record.streamed},
      {"deltas", record.deltas},
      {"first_delta_ms", record.first_delta_ms ? nlohmann::json(*record.first_delta_ms) : nlohmann::json()}};
}

Accounting::Accounting(std::filesystem::path jsonl_path) : jsonl_path_(std::move(jsonl_path)) {
  if (jsonl_path_.empty()) return;
  std::error_code ec;
  if (jsonl_path_.has_parent_path()) std::filesystem::create_directories(jsonl_path_.parent_path(), ec);
  jsonl_.open(jsonl_path_, std::ios::app);
  if (!jsonl_) {
    throw ModelError(ErrorKind::cache_io, "cannot open the model accounting file " + jsonl_path_.string() +
                                              " for appending" + (ec ? " (" + ec.message() + ")" : ""));
  }
}

std::uint64_t Accounting::record(CallRecord record) {
  std::lock_guard lock(mutex_);
  record.seq = records_.size() + 1;
  if (jsonl_.is_open()) {
    // replace: an error text quoting a server's non-UTF-8 bytes must not break the log.
    jsonl_ << to_json(record).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    jsonl_.flush();
  }
  records_.push_back(std::move(record));
  return records_.back().seq;
}

std::vector<CallRecord> Accounting::records() const {
  std::lock_guard lock(mutex_);
  return records_;
}

AccountingTotals Accounting::totals() const {
  std::lock_guard lock(mutex_);
  AccountingTotals totals;
  for (const auto& record : records_) {
    ++totals.calls;
    if (record.cached) ++totals.cached;
    if (record.status != "ok") ++totals.failed;
    totals.prompt_tokens += record.usage.prompt_tokens;
    totals.completion_tokens += record.usage.completion_tokens;
    totals.total_tokens += record.usage.total_tokens;
    totals.latency_ms += record.latency_ms;
  }
  return totals;
}

}  // namespace aura::model
