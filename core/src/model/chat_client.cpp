#include "aura/model/chat_client.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <mutex>

#include <curl/curl.h>
#include <spdlog/spdlog.h>

#include "aura/model/chat_stream.hpp"
#include "aura/model/errors.hpp"

namespace aura::model {

namespace {

constexpr std::size_t kMaxResponseBytes = 64u << 20;  // a chat answer is far smaller
constexpr long kPollMs = 50;                          // how often an in-flight call checks cancel

void ensure_curl_initialized() {
  static std::once_flag once;
  // Process-wide and never cleaned up: other libraries may use libcurl too, and a global
  // cleanup at exit would race with them.
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

bool is_retryable_transport(CURLcode code) {
  switch (code) {
    case CURLE_COULDNT_RESOLVE_PROXY:
    case CURLE_COULDNT_RESOLVE_HOST:
    case CURLE_COULDNT_CONNECT:
    case CURLE_PARTIAL_FILE:
    case CURLE_OPERATION_TIMEDOUT:
    case CURLE_SSL_CONNECT_ERROR:
    case CURLE_GOT_NOTHING:
    case CURLE_SEND_ERROR:
    case CURLE_RECV_ERROR:
    case CURLE_HTTP2:
    case CURLE_HTTP2_STREAM:
      return true;
    default:
      return false;
  }
}

std::string trim(std::string text) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  text.erase(text.begin(), std::find_if(text.begin(), text.end(), not_space));
  text.erase(std::find_if(text.rbegin(), text.rend(), not_space).base(), text.end());
  return text;
}

std::string excerpt(const std::string& text, std::size_t limit = 300) {
  std::string out = text.substr(0, limit);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  if (text.size() > limit) out += "...";
  return out;
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

}  // namespace

namespace detail {

// One attempt's receive state. For a streamed call (on_delta set), a 2xx answer with
// Content-Type text/event-stream is parsed as it arrives instead of being only buffered.
struct Transfer {
  std::string body;
  std::optional<std::string> retry_after;
  const Cancellation* cancellation = nullptr;
  bool too_large = false;

  bool stream_requested = false;
  const DeltaCallback* on_delta = nullptr;  // may point to an empty function
  std::chrono::steady_clock::time_point start;
  int status = 0;            // of the latest status line
  std::string content_type;  // of the latest response, lower case
  SseParser parser;
  StreamAssembler assembler;
  std::vector<std::string> deltas;
  std::optional<double> first_delta_ms;
  std::exception_ptr failure;  // a malformed chunk or an exception from on_delta

  bool streaming() const {
    return stream_requested && status >= 200 && status < 300 && content_type.rfind("text/event-stream", 0) == 0;
  }

  void deliver(std::string_view data) {
    std::optional<std::string> delta = assembler.add(data);
    if (!delta) return;
    if (!first_delta_ms)
      first_delta_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (*on_delta) (*on_delta)(*delta);
    deltas.push_back(std::move(*delta));
  }
};

}  // namespace detail

namespace {

using detail::Transfer;

std::size_t on_body(char* data, std::size_t size, std::size_t count, void* user) {
  auto* transfer = static_cast<Transfer*>(user);
  const std::size_t bytes = size * count;
  if (transfer->body.size() + bytes > kMaxResponseBytes) {
    transfer->too_large = true;
    return 0;  // aborts the transfer with CURLE_WRITE_ERROR
  }
  transfer->body.append(data, bytes);
  if (transfer->streaming()) {
    try {
      transfer->parser.feed(std::string_view(data, bytes), [transfer](std::string_view event) { transfer->deliver(event); });
    } catch (...) {
      transfer->failure = std::current_exception();
      return 0;  // aborts the transfer; the failure is reported after it
    }
  }
  return bytes;
}

std::size_t on_header(char* data, std::size_t size, std::size_t count, void* user) {
  auto* transfer = static_cast<Transfer*>(user);
  const std::size_t bytes = size * count;
  const std::string line(data, bytes);
  if (line.rfind("HTTP/", 0) == 0) {
    transfer->retry_after.reset();  // a new response (after 100 Continue or a redirect)
    transfer->content_type.clear();
    const auto space = line.find(' ');
    transfer->status = space == std::string::npos ? 0 : std::atoi(line.c_str() + space + 1);
    return bytes;
  }
  const auto colon = line.find(':');
  if (colon == std::string::npos) return bytes;
  const std::string name = lower(line.substr(0, colon));
  if (name == "retry-after") transfer->retry_after = trim(line.substr(colon + 1));
  if (name == "content-type") transfer->content_type = lower(trim(line.substr(colon + 1)));
  return bytes;
}

int on_progress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
  const auto* transfer = static_cast<const Transfer*>(user);
  return transfer->cancellation->cancelled() ? 1 : 0;  // non-zero aborts the transfer
}

struct EasyDeleter {
  void operator()(CURL* handle) const { curl_easy_cleanup(handle); }
};
struct MultiDeleter {
  void operator()(CURLM* handle) const { curl_multi_cleanup(handle); }
};
struct HeaderListDeleter {
  void operator()(curl_slist* list) const { curl_slist_free_all(list); }
};

}  // namespace

std::string redact(std::string text, const std::string& secret) {
  if (secret.empty()) return text;
  for (std::size_t at = text.find(secret); at != std::string::npos; at = text.find(secret, at + 3)) {
    text.replace(at, secret.size(), "***");
  }
  return text;
}

std::optional<double> parse_retry_after(const std::string& value) {
  const std::string text = trim(value);
  if (text.empty() || text.size() > 12) return std::nullopt;
  bool dot = false;
  for (char c : text) {
    if (c == '.' && !dot) dot = true;
    else if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
  }
  if (text == ".") return std::nullopt;
  return std::strtod(text.c_str(), nullptr);
}

std::chrono::milliseconds retry_delay(const EndpointConfig& config, int retry,
                                      std::optional<double> retry_after_s) {
  double seconds = 0;
  if (retry_after_s) {
    seconds = std::min(*retry_after_s, config.backoff_max_s);
  } else {
    const double exponential = config.backoff_initial_s * std::pow(2.0, std::max(0, retry - 1));
    const double capped = std::min(exponential, config.backoff_max_s);
    const std::uint64_t bits = splitmix64(config.jitter_seed ^ (0x100000001b3ull * static_cast<std::uint64_t>(retry)));
    const double unit = static_cast<double>(bits >> 11) / static_cast<double>(1ull << 53);  // [0, 1)
    seconds = capped * (1.0 - config.backoff_jitter * unit);
  }
  return std::chrono::milliseconds(static_cast<long long>(std::llround(std::max(0.0, seconds) * 1000.0)));
}

void Cancellation::cancel() {
  {
    std::lock_guard lock(mutex_);  // a sleeper between its check and its wait sees the store
    cancelled_.store(true);
  }
  changed_.notify_all();
}

bool Cancellation::cancelled() const { return cancelled_.load(); }

bool Cancellation::sleep_for(std::chrono::milliseconds duration) const {
  std::unique_lock lock(mutex_);
  return !changed_.wait_for(lock, duration, [this] { return cancelled_.load(); });
}

struct detail::Attempt {
  enum class Outcome { answered, transport, cancelled };
  Outcome outcome = Outcome::transport;
  CURLcode code = CURLE_OK;
  int http_status = 0;
  std::string body;
  std::string error;  // transport error text
  std::optional<double> retry_after_s;
};

ChatClient::ChatClient(EndpointConfig config)
    : config_(std::move(config)), cancellation_(std::make_shared<Cancellation>()) {
  ensure_curl_initialized();
}

ChatClient::~ChatClient() = default;

void ChatClient::cancel() { cancellation_->cancel(); }
bool ChatClient::cancelled() const { return cancellation_->cancelled(); }

std::string ChatClient::url() const { return config_.base_url + "/chat/completions"; }

std::optional<std::string> ChatClient::probe(double timeout_s) const {
  std::unique_ptr<CURL, EasyDeleter> easy(curl_easy_init());
  if (!easy) return "libcurl could not create a handle";
  CURL* h = easy.get();
  char error_buffer[CURL_ERROR_SIZE] = {};
  const std::string target = url();
  curl_easy_setopt(h, CURLOPT_URL, target.c_str());
  curl_easy_setopt(h, CURLOPT_CONNECT_ONLY, 1L);
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(std::max(1LL, std::llround(timeout_s * 1000.0))));
  curl_easy_setopt(h, CURLOPT_ERRORBUFFER, error_buffer);
  if (config_.proxy) curl_easy_setopt(h, CURLOPT_PROXY, config_.proxy->c_str());
  if (!config_.ca_file.empty()) curl_easy_setopt(h, CURLOPT_CAINFO, config_.ca_file.c_str());
  const CURLcode result = curl_easy_perform(h);
  if (result == CURLE_OK) return std::nullopt;
  return std::string(curl_easy_strerror(result)) + (error_buffer[0] ? std::string(" (") + error_buffer + ")" : "");
}

detail::Attempt ChatClient::attempt_once(const std::string& body, const std::string& key, Transfer& transfer) const {
  detail::Attempt attempt;
  transfer.cancellation = cancellation_.get();
  std::unique_ptr<CURL, EasyDeleter> easy(curl_easy_init());
  std::unique_ptr<CURLM, MultiDeleter> multi(curl_multi_init());
  if (!easy || !multi) {
    attempt.error = "libcurl could not create a handle";
    return attempt;
  }
  curl_slist* raw_headers = nullptr;
  raw_headers = curl_slist_append(raw_headers, "Content-Type: application/json");
  raw_headers = curl_slist_append(raw_headers, transfer.stream_requested ? "Accept: text/event-stream, application/json"
                                                                        : "Accept: application/json");
  raw_headers = curl_slist_append(raw_headers, "Expect:");  // no 100-continue round trip
  if (!key.empty()) raw_headers = curl_slist_append(raw_headers, ("Authorization: Bearer " + key).c_str());
  std::unique_ptr<curl_slist, HeaderListDeleter> headers(raw_headers);

  char error_buffer[CURL_ERROR_SIZE] = {0};
  const std::string target = url();
  CURL* h = easy.get();
  curl_easy_setopt(h, CURLOPT_URL, target.c_str());
  curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
  curl_easy_setopt(h, CURLOPT_POST, 1L);
  curl_easy_setopt(h, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, headers.get());
  curl_easy_setopt(h, CURLOPT_USERAGENT, "aura-model-client/1");
  curl_easy_setopt(h, CURLOPT_ACCEPT_ENCODING, "");
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, on_body);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &transfer);
  curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, on_header);
  curl_easy_setopt(h, CURLOPT_HEADERDATA, &transfer);
  curl_easy_setopt(h, CURLOPT_NOPROGRESS, 0L);
  curl_easy_setopt(h, CURLOPT_XFERINFOFUNCTION, on_progress);
  curl_easy_setopt(h, CURLOPT_XFERINFODATA, &transfer);
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, static_cast<long>(std::llround(config_.timeout_s * 1000.0)));
  curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS,
                   static_cast<long>(std::max(1LL, std::llround(config_.connect_timeout_s * 1000.0))));
  curl_easy_setopt(h, CURLOPT_ERRORBUFFER, error_buffer);
  if (config_.proxy) curl_easy_setopt(h, CURLOPT_PROXY, config_.proxy->c_str());
  if (!config_.ca_file.empty()) curl_easy_setopt(h, CURLOPT_CAINFO, config_.ca_file.c_str());

  curl_multi_add_handle(multi.get(), h);
  int running = 0;
  CURLMcode multi_code = curl_multi_perform(multi.get(), &running);
  while (multi_code == CURLM_OK && running > 0) {
    if (cancellation_->cancelled()) break;
    multi_code = curl_multi_poll(multi.get(), nullptr, 0, kPollMs, nullptr);
    if (multi_code == CURLM_OK) multi_code = curl_multi_perform(multi.get(), &running);
  }
  CURLcode result = CURLE_OK;
  bool finished = false;
  int queued = 0;
  while (CURLMsg* message = curl_multi_info_read(multi.get(), &queued)) {
    if (message->msg == CURLMSG_DONE && message->easy_handle == h) {
      result = message->data.result;
      finished = true;
    }
  }
  curl_multi_remove_handle(multi.get(), h);

  if (cancellation_->cancelled() || result == CURLE_ABORTED_BY_CALLBACK) {
    attempt.outcome = detail::Attempt::Outcome::cancelled;
    return attempt;
  }
  if (multi_code != CURLM_OK || !finished) {
    attempt.error = std::string("libcurl multi error: ") + curl_multi_strerror(multi_code);
    return attempt;
  }
  if (result != CURLE_OK) {
    attempt.code = result;
    attempt.error = curl_easy_strerror(result);
    if (transfer.too_large) attempt.error = "the response exceeded " + std::to_string(kMaxResponseBytes) + " bytes";
    else if (error_buffer[0] != '\0') attempt.error += std::string(" (") + error_buffer + ")";
    return attempt;
  }
  long status = 0;
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
  attempt.outcome = detail::Attempt::Outcome::answered;
  attempt.http_status = static_cast<int>(status);
  attempt.body = std::move(transfer.body);
  if (transfer.retry_after) attempt.retry_after_s = parse_retry_after(*transfer.retry_after);
  return attempt;
}

CallResult ChatClient::complete(const std::string& body) const { return run(body, nullptr); }

CallResult ChatClient::complete_stream(const std::string& body, const DeltaCallback& on_delta) const {
  return run(body, &on_delta);
}

namespace {

using detail::Attempt;
using detail::Transfer;

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Why an attempt failed, and whether another may follow.
struct Failure {
  ErrorKind kind = ErrorKind::transport;
  int status = 0;
  std::string error;
  bool retryable = false;
};

// A malformed chunk seen while streaming (an exception of on_delta propagates as it is).
void rethrow_stream_failure(const Transfer& transfer, const std::string& prefix, const std::string& key, int attempt) {
  if (!transfer.failure) return;
  try {
    std::rethrow_exception(transfer.failure);
  } catch (const ModelError& error) {
    throw ModelError(error.kind(), redact(prefix + "HTTP " + std::to_string(transfer.status) + ", " + error.what(), key),
                     transfer.status, attempt);
  }
}

// A 2xx answer, parsed (or assembled from its stream).
CallResult answered(Attempt& attempt, Transfer& transfer, const DeltaCallback* on_delta, const std::string& prefix,
                    const std::string& key, int attempt_number) {
  const int status = attempt.http_status;
  CallResult result;
  try {
    if (transfer.streaming()) {
      result.response = transfer.assembler.response();
    } else {
      result.response = parse_chat_response(attempt.body);
      if (on_delta && !result.response.content.empty()) {  // the server ignored "stream": one delta
        transfer.first_delta_ms = ms_since(transfer.start);
        if (*on_delta) (*on_delta)(result.response.content);
        transfer.deltas.push_back(result.response.content);
      }
    }
  } catch (const ModelError& error) {
    throw ModelError(ErrorKind::bad_response, redact(prefix + "HTTP " + std::to_string(status) + ", " + error.what(), key),
                     status, attempt_number);
  }
  result.body_text = std::move(attempt.body);
  result.http_status = status;
  result.attempts = attempt_number;
  result.latency_ms = ms_since(transfer.start);
  result.streamed = on_delta != nullptr;
  result.deltas = std::move(transfer.deltas);
  result.first_delta_ms = transfer.first_delta_ms;
  return result;
}

// A non-2xx answer: 429 and 5xx may be retried; 401/403 say where the key came from.
Failure http_failure(const Attempt& attempt, const EndpointConfig& config, const std::string& key) {
  const int status = attempt.http_status;
  Failure f{ErrorKind::http_status, status, "HTTP " + std::to_string(status), status == 429 || status >= 500};
  if (!attempt.body.empty()) f.error += ": " + excerpt(attempt.body);
  if (status == 401 || status == 403) {
    if (config.api_key_env.empty()) f.error += " (no api_key_env is configured for this endpoint)";
    else if (key.empty()) f.error += " (environment variable " + config.api_key_env + ", named by api_key_env, is not set)";
    else f.error += " (the key from environment variable " + config.api_key_env + " was refused)";
  }
  return f;
}

// No answer: a timeout or a transport error. A stream cut after some deltas is never
// retried, since the caller would see part of the answer twice.
Failure transport_failure(const Attempt& attempt, const Transfer& transfer, const EndpointConfig& config,
                          const std::string& prefix, const std::string& key, int attempt_number) {
  const bool timed_out = attempt.code == CURLE_OPERATION_TIMEDOUT;
  Failure f;
  f.kind = timed_out ? ErrorKind::timeout : ErrorKind::transport;
  f.error = timed_out ? "no complete answer within timeout_s " + nlohmann::json(config.timeout_s).dump() + " (" +
                            attempt.error + ")"
                      : "transport error: " + attempt.error;
  f.retryable = is_retryable_transport(attempt.code);
  if (!transfer.streaming()) return f;
  f.status = transfer.status;
  f.error += "; the stream was cut after " + std::to_string(transfer.assembler.chunks()) + " chunks and " +
             std::to_string(transfer.deltas.size()) + " deltas, before \"data: [DONE]\"";
  if (!transfer.deltas.empty())
    throw ModelError(f.kind, redact(prefix + f.error, key) + " (attempt " + std::to_string(attempt_number) +
                                 ", not retried once deltas were delivered)",
                     f.status, attempt_number);
  return f;
}

}  // namespace

CallResult ChatClient::run(const std::string& body, const DeltaCallback* on_delta) const {
  const std::string prefix = "model endpoint \"" + config_.name + "\" (" + url() + "): ";
  if (cancellation_->cancelled()) {
    throw ModelError(ErrorKind::cancelled, prefix + "cancelled: the model client is shutting down");
  }
  std::string key;
  if (!config_.api_key_env.empty()) {
    if (const char* value = std::getenv(config_.api_key_env.c_str())) key = value;
  }
  const int max_attempts = 1 + config_.max_retries;
  const auto start = std::chrono::steady_clock::now();
  for (int attempt_number = 1;; ++attempt_number) {
    Transfer transfer;
    transfer.stream_requested = on_delta != nullptr;
    transfer.on_delta = on_delta;
    transfer.start = start;
    Attempt attempt = attempt_once(body, key, transfer);
    rethrow_stream_failure(transfer, prefix, key, attempt_number);
    if (attempt.outcome == Attempt::Outcome::cancelled) {
      throw ModelError(ErrorKind::cancelled, prefix + "cancelled during attempt " + std::to_string(attempt_number) +
                                                 ": the model client is shutting down",
                       0, attempt_number);
    }
    const bool got_answer = attempt.outcome == Attempt::Outcome::answered;
    if (got_answer && attempt.http_status >= 200 && attempt.http_status < 300)
      return answered(attempt, transfer, on_delta, prefix, key, attempt_number);
    Failure failure = got_answer ? http_failure(attempt, config_, key)
                                 : transport_failure(attempt, transfer, config_, prefix, key, attempt_number);
    failure.error = redact(std::move(failure.error), key);
    if (!failure.retryable) {
      throw ModelError(failure.kind, prefix + failure.error + " (attempt " + std::to_string(attempt_number) + ", not retried)",
                       failure.status, attempt_number);
    }
    if (attempt_number == max_attempts) {
      throw ModelError(failure.kind, prefix + failure.error + " (gave up after " + std::to_string(attempt_number) +
                                         (attempt_number == 1 ? " attempt)" : " attempts)"),
                       failure.status, attempt_number);
    }
    const auto delay = retry_delay(config_, attempt_number, attempt.retry_after_s);
    spdlog::warn("{}attempt {}/{} failed: {}; retrying in {} ms{}", prefix, attempt_number, max_attempts,
                 failure.error, delay.count(), attempt.retry_after_s ? " (Retry-After)" : "");
    if (!cancellation_->sleep_for(delay)) {
      throw ModelError(ErrorKind::cancelled, prefix + "cancelled while waiting to retry: the model client is shutting down",
                       failure.status, attempt_number);
    }
  }
}

}  // namespace aura::model
