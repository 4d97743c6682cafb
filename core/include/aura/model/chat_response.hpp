// aura/model/chat_response.hpp -- reading an OpenAI-compatible chat completion response.
//
// Required: a JSON object with choices[0].message.content a string. Optional: usage
// {prompt_tokens, completion_tokens, total_tokens} (non-negative integers when present;
// some servers omit it) and choices[0].finish_reason. Anything else is an error of kind
// bad_response naming the field ("response: /choices/0/message/content: found null,
// expected a string"). Pure functions; safe from any thread.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace aura::model {

struct Usage {
  bool reported = false;  // the response carried a usage object
  long long prompt_tokens = 0;
  long long completion_tokens = 0;
  long long total_tokens = 0;
};

struct ChatResponse {
  nlohmann::json body;        // the whole response as parsed
  std::string content;        // choices[0].message.content
  std::string finish_reason;  // "" when absent
  Usage usage;

  // content parsed as JSON (for structured output); ModelError(bad_response) when it is not.
  nlohmann::json content_json() const;
};

// Parses a response body text. Throws ModelError(bad_response).
ChatResponse parse_chat_response(std::string_view body_text);
// Same for an already parsed body.
ChatResponse parse_chat_response_json(nlohmann::json body);

}  // namespace aura::model
