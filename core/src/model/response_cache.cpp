#include "aura/model/response_cache.hpp"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include "aura/model/codec.hpp"
#include "aura/model/errors.hpp"
#include "aura/json/parse.hpp"
#include "aura/json/text_file.hpp"

namespace aura::model {

namespace {

constexpr const char* kFormat = "aura-model-cache/1";

nlohmann::json canonicalize(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::object: {
      nlohmann::json out = nlohmann::json::object();
      for (const auto& [key, item] : value.items()) out[key] = canonicalize(item);
      return out;
    }
    case nlohmann::json::value_t::array: {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& item : value) out.push_back(canonicalize(item));
      return out;
    }
    case nlohmann::json::value_t::number_float: {
      const double number = value.get<double>();
      if (std::isfinite(number) && std::trunc(number) == number && std::fabs(number) < 9007199254740992.0) {
        return nlohmann::json(static_cast<long long>(number));
      }
      return value;
    }
    default:
      return value;
  }
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

const char* to_string(CacheMode mode) {
  switch (mode) {
    case CacheMode::off: return "off";
    case CacheMode::record: return "record";
    case CacheMode::replay: return "replay";
    case CacheMode::replay_or_call: return "replay-or-call";
  }
  return "off";
}

std::optional<CacheMode> parse_cache_mode(std::string_view text) {
  if (text == "off") return CacheMode::off;
  if (text == "record") return CacheMode::record;
  if (text == "replay") return CacheMode::replay;
  if (text == "replay-or-call") return CacheMode::replay_or_call;
  return std::nullopt;
}

std::string canonical_json(const nlohmann::json& value) {
  // Object keys come out sorted (nlohmann::json keeps objects in a std::map).
  return canonicalize(value).dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
}

std::string request_key(const nlohmann::json& body) {
  Sha256 hash;
  hash.update(kFormat).update("\n").update(canonical_json(body));
  return hash.hex_digest();
}

nlohmann::json strip_image_payloads(const nlohmann::json& body) {
  nlohmann::json out = body;
  if (!out.is_object() || !out.contains("messages") || !out["messages"].is_array()) return out;
  for (auto& message : out["messages"]) {
    if (!message.is_object() || !message.contains("content") || !message["content"].is_array()) continue;
    for (auto& part : message["content"]) {
      if (part.is_object() && part.contains("input_audio") && part["input_audio"].is_object() &&
          part["input_audio"].contains("data") && part["input_audio"]["data"].is_string()) {
        const std::string data = part["input_audio"]["data"].get<std::string>();
        part["input_audio"]["data"] = "sha256:" + sha256_hex(data) + ";bytes=" + std::to_string(data.size());
        continue;
      }
      if (!part.is_object() || !part.contains("image_url") || !part["image_url"].is_object()) continue;
      auto& image = part["image_url"];
      if (!image.contains("url") || !image["url"].is_string()) continue;
      const std::string url = image["url"].get<std::string>();
      if (url.rfind("data:", 0) != 0) continue;
      image["url"] = "sha256:" + sha256_hex(url) + ";bytes=" + std::to_string(url.size());
    }
  }
  return out;
}

ResponseCache::ResponseCache(std::filesystem::path directory, CacheMode mode)
    : directory_(std::move(directory)), mode_(mode) {
  if (mode_ == CacheMode::off) return;
  if (directory_.empty()) {
    throw ModelError(ErrorKind::cache_io, std::string("model cache mode ") + to_string(mode_) +
                                              " needs a cache directory, none was given");
  }
  if (mode_ == CacheMode::record || mode_ == CacheMode::replay_or_call) {
    std::error_code ec;
    std::filesystem::create_directories(directory_, ec);
    if (ec) {
      throw ModelError(ErrorKind::cache_io,
                       "cannot create the model cache directory " + directory_.string() + ": " + ec.message());
    }
  }
}

std::filesystem::path ResponseCache::file_for(const std::string& key) const { return directory_ / (key + ".json"); }

std::optional<CacheEntry> ResponseCache::load(const std::string& key) const {
  const std::filesystem::path path = file_for(key);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  std::vector<Diagnostic> problems;
  const std::optional<std::string> text = aura::json::read_text_file(path, problems);
  if (!text) throw ModelError(ErrorKind::cache_io, "cannot read the model cache file " + problems.front().to_string());
  const auto bad = [&](const std::string& what) {
    return ModelError(ErrorKind::cache_io, "model cache file " + path.string() + ": " + what +
                                               " (delete the file to record it again)");
  };
  const std::optional<nlohmann::json> parsed = aura::json::parse_text(*text, path.string(), problems);
  if (!parsed) throw bad(problems.front().message);
  const nlohmann::json& file = *parsed;
  if (!file.is_object()) throw bad("not a JSON object");
  if (file.value("format", std::string()) != kFormat) throw bad(std::string("/format: expected \"") + kFormat + "\"");
  if (file.value("key", std::string()) != key) throw bad("/key: does not match the file name");
  if (!file.contains("response") || !file["response"].is_object()) throw bad("/response: expected an object");
  CacheEntry entry;
  entry.key = key;
  entry.endpoint = file.value("endpoint", std::string());
  entry.model = file.value("model", std::string());
  if (file.contains("latency_ms") && file["latency_ms"].is_number()) entry.latency_ms = file["latency_ms"].get<double>();
  entry.response = file["response"];
  if (const auto stream = file.find("stream"); stream != file.end()) {
    if (!stream->is_object() || !stream->contains("deltas") || !(*stream)["deltas"].is_array())
      throw bad("/stream: expected an object {\"deltas\": [strings]}");
    std::vector<std::string> deltas;
    std::string joined;
    for (const auto& delta : (*stream)["deltas"]) {
      if (!delta.is_string()) throw bad("/stream/deltas: expected strings only");
      deltas.push_back(delta.get<std::string>());
      joined += deltas.back();
    }
    const nlohmann::json* content = nullptr;
    const nlohmann::json& response = entry.response;
    if (response.contains("choices") && response["choices"].is_array() && !response["choices"].empty() &&
        response["choices"][0].is_object() && response["choices"][0].contains("message") &&
        response["choices"][0]["message"].is_object() && response["choices"][0]["message"].contains("content"))
      content = &response["choices"][0]["message"]["content"];
    if (!content || !content->is_string() || content->get_ref<const std::string&>() != joined)
      throw bad("/stream/deltas: do not join to /response/choices/0/message/content");
    entry.deltas = std::move(deltas);
  }
  return entry;
}

void ResponseCache::store(const nlohmann::json& request_body, const CacheEntry& entry) const {
  nlohmann::json file = {{"format", kFormat},
                         {"key", entry.key},
                         {"endpoint", entry.endpoint},
                         {"model", entry.model},
                         {"latency_ms", entry.latency_ms},
                         {"request", strip_image_payloads(request_body)},
                         {"response", entry.response}};
  if (entry.deltas) file["stream"] = {{"deltas", *entry.deltas}};
  const std::string text = file.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path final_path = file_for(entry.key);
  const std::filesystem::path temp_path =
      directory_ / ("." + entry.key + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++));
  const int fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw ModelError(ErrorKind::cache_io, "cannot create " + temp_path.string() + ": " + errno_text());
  }
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = errno_text();
      ::close(fd);
      ::unlink(temp_path.c_str());
      throw ModelError(ErrorKind::cache_io, "cannot write " + temp_path.string() + ": " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed || std::rename(temp_path.c_str(), final_path.c_str()) != 0) {
    const std::string reason = errno_text();
    ::unlink(temp_path.c_str());
    throw ModelError(ErrorKind::cache_io, "cannot write the model cache file " + final_path.string() + ": " + reason);
  }
}

}  // namespace aura::model
