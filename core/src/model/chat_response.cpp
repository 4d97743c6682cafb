#include "json_type_name.hpp"
#include "aura/model/chat_response.hpp"

#include "aura/model/errors.hpp"

namespace aura::model {

namespace {

[[noreturn]] void fail(const std::string& pointer, const std::string& message) {
  throw ModelError(ErrorKind::bad_response, "response: " + pointer + ": " + message);
}

using detail::type_name;

long long token_count(const nlohmann::json& usage, const char* field) {
  const auto it = usage.find(field);
  if (it == usage.end() || it->is_null()) return 0;
  if (it->is_number_unsigned()) {
    const auto value = it->get<std::uint64_t>();
    if (value > static_cast<std::uint64_t>(1) << 53) fail(std::string("/usage/") + field, "token count out of range");
    return static_cast<long long>(value);
  }
  if (it->is_number_integer() && it->get<long long>() >= 0) return it->get<long long>();
  fail(std::string("/usage/") + field, "found " + type_name(*it) + (it->is_number() ? " " + it->dump() : "") +
                                           ", expected a non-negative integer");
}

}  // namespace

ChatResponse parse_chat_response(std::string_view body_text) {
  nlohmann::json body = nlohmann::json::parse(body_text.begin(), body_text.end(), nullptr, false);
  if (body.is_discarded()) {
    std::string excerpt(body_text.substr(0, 120));
    for (char& c : excerpt) {
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    }
    throw ModelError(ErrorKind::bad_response,
                     "response: the body is not valid JSON (" + std::to_string(body_text.size()) +
                         " bytes, starting \"" + excerpt + "\")");
  }
  return parse_chat_response_json(std::move(body));
}

ChatResponse parse_chat_response_json(nlohmann::json body) {
  if (!body.is_object()) fail("", "found " + type_name(body) + ", expected a JSON object");
  const auto choices = body.find("choices");
  if (choices == body.end()) {
    const auto error = body.find("error");
    if (error != body.end()) {
      std::string detail = error->is_object() && error->contains("message") && (*error)["message"].is_string()
                               ? (*error)["message"].get<std::string>()
                               : error->dump();
      if (detail.size() > 300) detail = detail.substr(0, 300) + "...";
      fail("/choices", "missing; the endpoint reported an error: " + detail);
    }
    fail("/choices", "missing, expected an array of choices");
  }
  if (!choices->is_array()) fail("/choices", "found " + type_name(*choices) + ", expected an array");
  if (choices->empty()) fail("/choices", "found an empty array, expected at least one choice");
  const nlohmann::json& choice = (*choices)[0];
  if (!choice.is_object()) fail("/choices/0", "found " + type_name(choice) + ", expected an object");
  const auto message = choice.find("message");
  if (message == choice.end()) fail("/choices/0/message", "missing, expected an object");
  if (!message->is_object()) fail("/choices/0/message", "found " + type_name(*message) + ", expected an object");
  const auto content = message->find("content");
  if (content == message->end()) fail("/choices/0/message/content", "missing, expected a string");
  if (!content->is_string()) {
    std::string hint;
    if (message->contains("refusal") && (*message)["refusal"].is_string())
      hint = " (the model refused: " + (*message)["refusal"].get<std::string>().substr(0, 200) + ")";
    else if (message->contains("tool_calls"))
      hint = " (the model answered with tool_calls, which this client does not use)";
    fail("/choices/0/message/content", "found " + type_name(*content) + ", expected a string" + hint);
  }

  ChatResponse response;
  response.content = content->get<std::string>();
  const auto finish = choice.find("finish_reason");
  if (finish != choice.end() && !finish->is_null()) {
    if (!finish->is_string()) fail("/choices/0/finish_reason", "found " + type_name(*finish) + ", expected a string");
    response.finish_reason = finish->get<std::string>();
  }
  const auto usage = body.find("usage");
  if (usage != body.end() && !usage->is_null()) {
    if (!usage->is_object()) fail("/usage", "found " + type_name(*usage) + ", expected an object");
    response.usage.reported = true;
    response.usage.prompt_tokens = token_count(*usage, "prompt_tokens");
    response.usage.completion_tokens = token_count(*usage, "completion_tokens");
    response.usage.total_tokens = token_count(*usage, "total_tokens");
    if (!usage->contains("total_tokens"))
      response.usage.total_tokens = response.usage.prompt_tokens + response.usage.completion_tokens;
  }
  response.body = std::move(body);
  return response;
}

nlohmann::json ChatResponse::content_json() const {
  nlohmann::json parsed = nlohmann::json::parse(content, nullptr, false);
  if (parsed.is_discarded()) {
    std::string excerpt = content.substr(0, 120);
    throw ModelError(ErrorKind::bad_response,
                     "response: /choices/0/message/content: not valid JSON (finish_reason \"" + finish_reason +
                         "\"), starting \"" + excerpt + "\"");
  }
  return parsed;
}

}  // namespace aura::model
