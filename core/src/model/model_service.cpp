#include "json_type_name.hpp"
#include "aura/model/model_service.hpp"

#include <chrono>

#include <spdlog/spdlog.h>

#include "aura/model/codec.hpp"
#include "aura/model/errors.hpp"

namespace aura::model {

namespace {

constexpr const char* kEndpointField = "x-aura-endpoint";

[[noreturn]] void invalid(const std::string& pointer, const std::string& message) {
  throw ModelError(ErrorKind::invalid_request, "model request: " + (pointer.empty() ? std::string("/") : pointer) +
                                                   ": " + message);
}

using detail::type_name;

void check_part(const nlohmann::json& part, const std::string& pointer) {
  if (!part.is_object()) invalid(pointer, std::string("found ") + type_name(part) + ", expected a content part object");
  const auto type = part.find("type");
  if (type == part.end() || !type->is_string())
    invalid(pointer + "/type", "expected \"text\", \"image_url\" or \"input_audio\"");
  if (*type == "text") {
    if (!part.contains("text") || !part["text"].is_string()) invalid(pointer + "/text", "expected a string");
  } else if (*type == "image_url") {
    if (!part.contains("image_url") || !part["image_url"].is_object())
      invalid(pointer + "/image_url", "expected an object {\"url\": \"data:image/jpeg;base64,...\"}");
    const nlohmann::json& image = part["image_url"];
    if (!image.contains("url") || !image["url"].is_string()) invalid(pointer + "/image_url/url", "expected a string");
    const std::string& url = image["url"].get_ref<const std::string&>();
    if (url.rfind("data:", 0) == 0 && (url.rfind("data:image/", 0) != 0 || url.find(";base64,") == std::string::npos))
      invalid(pointer + "/image_url/url", "found a data URL that is not \"data:image/<type>;base64,...\"");
  } else if (*type == "input_audio") {
    if (!part.contains("input_audio") || !part["input_audio"].is_object())
      invalid(pointer + "/input_audio", "expected an object {\"data\": \"<base64>\", \"format\": \"wav\"}");
    const nlohmann::json& audio = part["input_audio"];
    if (!audio.contains("data") || !audio["data"].is_string() || audio["data"].get_ref<const std::string&>().empty())
      invalid(pointer + "/input_audio/data", "expected a non-empty base64 string");
    if (!base64_decode(audio["data"].get_ref<const std::string&>()))
      invalid(pointer + "/input_audio/data", "found a string that is not padded standard base64");
    if (!audio.contains("format") || (audio["format"] != "wav" && audio["format"] != "mp3"))
      invalid(pointer + "/input_audio/format",
              "found " + (audio.contains("format") ? audio["format"].dump() : std::string("nothing")) +
                  ", expected \"wav\" or \"mp3\"");
  } else {
    invalid(pointer + "/type", "found " + type->dump() + ", expected \"text\", \"image_url\" or \"input_audio\"");
  }
}

void check_request(const nlohmann::json& request) {
  if (!request.is_object()) invalid("", std::string("found ") + type_name(request) + ", expected a JSON object");
  const auto messages = request.find("messages");
  if (messages == request.end()) invalid("/messages", "missing, expected an array of messages");
  if (!messages->is_array() || messages->empty())
    invalid("/messages", std::string("found ") + (messages->is_array() ? "an empty array" : type_name(*messages)) +
                             ", expected a non-empty array of messages");
  for (std::size_t i = 0; i < messages->size(); ++i) {
    const std::string pointer = "/messages/" + std::to_string(i);
    const nlohmann::json& message = (*messages)[i];
    if (!message.is_object()) invalid(pointer, std::string("found ") + type_name(message) + ", expected an object");
    const auto role = message.find("role");
    static const char* const kRoles[] = {"system", "developer", "user", "assistant", "tool"};
    bool known_role = false;
    if (role != message.end() && role->is_string())
      for (const char* name : kRoles) known_role = known_role || *role == name;
    if (!known_role)
      invalid(pointer + "/role", std::string("found ") + (role == message.end() ? "nothing" : role->dump()) +
                                     ", expected one of system, developer, user, assistant, tool");
    const auto content = message.find("content");
    if (content == message.end()) invalid(pointer + "/content", "missing, expected a string or an array of parts");
    if (content->is_array()) {
      for (std::size_t j = 0; j < content->size(); ++j) check_part((*content)[j], pointer + "/content/" + std::to_string(j));
    } else if (!content->is_string() && !(content->is_null() && *role == "assistant")) {
      invalid(pointer + "/content", std::string("found ") + type_name(*content) + ", expected a string or an array of parts");
    }
  }
  if (const auto format = request.find("response_format"); format != request.end()) {
    if (!format->is_object() || !format->contains("type") || !(*format)["type"].is_string())
      invalid("/response_format", "expected an object with a \"type\" string");
    const std::string type = (*format)["type"].get<std::string>();
    if (type == "json_schema") {
      const auto schema = format->find("json_schema");
      if (schema == format->end() || !schema->is_object())
        invalid("/response_format/json_schema", "expected the nested object {\"name\", \"schema\", \"strict\"}");
      if (!schema->contains("name") || !(*schema)["name"].is_string())
        invalid("/response_format/json_schema/name", "expected a string");
      if (!schema->contains("schema") || !(*schema)["schema"].is_object())
        invalid("/response_format/json_schema/schema", "expected a JSON Schema object");
      if (schema->contains("strict") && !(*schema)["strict"].is_boolean())
        invalid("/response_format/json_schema/strict", "expected a boolean");
    } else if (type != "json_object" && type != "text") {
      invalid("/response_format/type", "found \"" + type + "\", expected \"json_schema\", \"json_object\" or \"text\"");
    }
  }
  if (const auto stream = request.find("stream"); stream != request.end() && !stream->is_boolean())
    invalid("/stream", std::string("found ") + type_name(*stream) + ", expected a boolean");
  if (const auto options = request.find("stream_options"); options != request.end() && !options->is_object())
    invalid("/stream_options", std::string("found ") + type_name(*options) + ", expected an object");
  if (const auto model = request.find("model"); model != request.end() && !model->is_string())
    invalid("/model", std::string("found ") + type_name(*model) + ", expected a string (it is replaced by the endpoint's model)");
  if (const auto endpoint = request.find(kEndpointField); endpoint != request.end() && !endpoint->is_string())
    invalid(std::string("/") + kEndpointField, std::string("found ") + type_name(*endpoint) + ", expected an endpoint name");
}

}  // namespace

ModelService::ModelService(std::map<std::string, EndpointConfig> endpoints, ModelServiceOptions options)
    : endpoints_(std::move(endpoints)),
      cache_(options.cache_dir, options.cache_mode),
      accounting_(options.accounting_jsonl) {
  for (const auto& [name, config] : endpoints_) {
    EndpointConfig named = config;
    named.name = name;
    clients_.emplace(name, std::make_unique<ChatClient>(std::move(named)));
  }
}

ModelService::~ModelService() = default;

void ModelService::shutdown() {
  for (auto& [name, client] : clients_) client->cancel();
}

const EndpointConfig& ModelService::select_endpoint(const nlohmann::json& request) const {
  std::string name;
  if (const auto field = request.find(kEndpointField); field != request.end()) name = field->get<std::string>();
  if (name.empty()) name = endpoints_.size() == 1 ? endpoints_.begin()->first : "default";
  const auto found = clients_.find(name);
  if (found == clients_.end()) {
    std::string known;
    for (const auto& [key, config] : endpoints_) known += (known.empty() ? "" : ", ") + key;
    throw ModelError(ErrorKind::not_configured,
                     "model request: no model endpoint \"" + name + "\" in the task profile's model_endpoints (" +
                         (known.empty() ? std::string("none configured") : "configured: " + known) + ")");
  }
  return found->second->config();
}

nlohmann::json ModelService::prepare(const nlohmann::json& request, const EndpointConfig& endpoint) const {
  check_request(request);
  nlohmann::json body = request;
  body.erase(kEndpointField);
  body["model"] = endpoint.model;
  if (!body.contains("temperature")) body["temperature"] = endpoint.temperature;
  if (endpoint.max_tokens && !body.contains("max_tokens")) body["max_tokens"] = *endpoint.max_tokens;
  return body;
}

ChatOutcome ModelService::chat(const nlohmann::json& request) { return chat(request, DeltaCallback()); }

ChatOutcome ModelService::chat(const nlohmann::json& request, const DeltaCallback& on_delta) {
  const auto start = std::chrono::steady_clock::now();
  CallRecord record;
  const auto elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  try {
    check_request(request);
    const EndpointConfig& endpoint = select_endpoint(request);
    record.endpoint = endpoint.name;
    record.model = endpoint.model;
    const nlohmann::json body = prepare(request, endpoint);
    record.streamed = body.value("stream", false);
    std::string body_text;
    try {
      body_text = body.dump();
      record.request_hash = request_key(body);
    } catch (const nlohmann::json::exception&) {
      invalid("", "a string is not valid UTF-8");
    }
    const CacheMode mode = cache_.mode();
    if (mode == CacheMode::replay || mode == CacheMode::replay_or_call) {
      if (auto entry = cache_.load(record.request_hash)) {
        const ChatResponse parsed = parse_chat_response_json(entry->response);
        if (record.streamed) {
          if (!entry->deltas)
            throw ModelError(ErrorKind::cache_io, "model cache file " + cache_.file_for(record.request_hash).string() +
                                                      ": /stream: missing for a streamed request (delete the file to record it again)");
          for (const std::string& delta : *entry->deltas)
            if (on_delta) on_delta(delta);
          record.deltas = entry->deltas->size();
        }
        record.cached = true;
        record.status = "ok";
        record.usage = parsed.usage;
        record.recorded_latency_ms = entry->latency_ms;
        record.latency_ms = elapsed_ms();
        record.seq = accounting_.record(record);
        return ChatOutcome{std::move(entry->response), std::move(record)};
      }
      if (mode == CacheMode::replay) {
        throw ModelError(ErrorKind::replay_miss,
                         "model replay: no cache entry for request key " + record.request_hash + " in " +
                             cache_.directory().string() + " (expected file " +
                             cache_.file_for(record.request_hash).string() +
                             "; record it first with cache mode record or replay-or-call)");
      }
    }
    check_reachable(endpoint);
    const ChatClient& client = *clients_.at(endpoint.name);
    const CallResult result = [&] {
      try {
        return record.streamed ? client.complete_stream(body_text, on_delta) : client.complete(body_text);
      } catch (const ModelError& error) {
        note_outcome(endpoint, &error);
        throw;
      }
    }();
    note_outcome(endpoint, nullptr);
    record.http_status = result.http_status;
    record.attempts = result.attempts;
    record.usage = result.response.usage;
    record.deltas = result.deltas.size();
    record.first_delta_ms = result.first_delta_ms;
    if (mode == CacheMode::record || mode == CacheMode::replay_or_call) {
      CacheEntry entry{record.request_hash, endpoint.name, endpoint.model, result.latency_ms, result.response.body, {}};
      if (record.streamed) entry.deltas = result.deltas;
      cache_.store(body, entry);
    }
    record.status = "ok";
    record.latency_ms = elapsed_ms();
    record.seq = accounting_.record(record);
    return ChatOutcome{result.response.body, std::move(record)};
  } catch (const ModelError& error) {
    record.status = to_string(error.kind());
    record.error = error.what();
    record.http_status = error.http_status();
    record.attempts = error.attempts();
    record.latency_ms = elapsed_ms();
    accounting_.record(record);
    throw;
  }
}

void ModelService::check_reachable(const EndpointConfig& endpoint) const {
  std::lock_guard lock(unreachable_mutex_);
  const auto found = unreachable_.find(endpoint.name);
  if (found == unreachable_.end()) return;
  const double left = std::chrono::duration<double>(found->second.until - std::chrono::steady_clock::now()).count();
  if (left <= 0) return;
  throw ModelError(ErrorKind::unreachable,
                   fmt::format("model endpoint \"{}\" is unreachable ({}); not called for another {:.1f} s "
                               "(unreachable_cooldown_s {})",
                               endpoint.name, found->second.cause, left, endpoint.unreachable_cooldown_s));
}

void ModelService::note_outcome(const EndpointConfig& endpoint, const ModelError* error) {
  std::lock_guard lock(unreachable_mutex_);
  if (!error) {
    if (unreachable_.erase(endpoint.name) > 0) spdlog::info("model endpoint \"{}\" answers again", endpoint.name);
    return;
  }
  if (endpoint.unreachable_cooldown_s <= 0) return;
  if (error->kind() != ErrorKind::transport && error->kind() != ErrorKind::timeout) return;
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(endpoint.unreachable_cooldown_s));
  unreachable_[endpoint.name] = Unreachable{until, error->what()};
  spdlog::warn("model endpoint \"{}\" is unreachable: {}; calls to it fail at once for {} s", endpoint.name,
               error->what(), endpoint.unreachable_cooldown_s);
}

ChatStatus ModelService::model_chat(const std::string& instance, std::string_view request_json,
                                    std::string& response) noexcept {
  try {
    const nlohmann::json request = nlohmann::json::parse(request_json.begin(), request_json.end(), nullptr, false);
    if (request.is_discarded()) {
      spdlog::warn("{}: model_chat: the request is not valid JSON ({} bytes)", instance, request_json.size());
      return ChatStatus::invalid_request;
    }
    response = chat(request).response.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return ChatStatus::ok;
  } catch (const ModelError& error) {
    // An unreachable endpoint was reported once, when it went down.
    spdlog::log(error.kind() == ErrorKind::unreachable ? spdlog::level::debug : spdlog::level::warn,
                "{}: model_chat failed ({}): {}", instance, to_string(error.kind()), error.what());
    return chat_status_for(error.kind());
  } catch (const std::exception& error) {
    spdlog::error("{}: model_chat failed: {}", instance, error.what());
    return ChatStatus::failed;
  } catch (...) {
    spdlog::error("{}: model_chat failed with an unknown exception", instance);
    return ChatStatus::failed;
  }
}

}  // namespace aura::model
