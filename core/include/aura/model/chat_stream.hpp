// aura/model/chat_stream.hpp -- reading a streamed chat completion ("stream": true).
//
// An OpenAI-compatible server answers a streamed request with server-sent events
// (Content-Type text/event-stream): one event per chunk, "data: {json}" where the JSON is a
// chat.completion.chunk with choices[0].delta.content, then "data: [DONE]". SseParser cuts
// the byte stream into events, whatever the boundaries at which the bytes arrive;
// StreamAssembler reads the chunks and assembles the answer into the body a non-streamed
// call would have returned ({"choices": [{"message": {"content": ...}, "finish_reason"}],
// "usage"}), so parse_chat_response_json and the cache treat both alike. Value types, one
// stream each; not shared between threads.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/model/chat_response.hpp"

namespace aura::model {

// Server-sent events as the WHATWG HTML standard defines them: lines end in LF, CRLF or CR
// (a CRLF split between two feeds counts once); a blank line ends an event; the values of
// its "data" fields are joined with "\n" (one space after the colon is dropped); lines
// starting with ':' are comments (keep-alives); other fields (event, id, retry) are ignored
// and an event without data is not delivered.
class SseParser {
 public:
  using DataHandler = std::function<void(std::string_view data)>;

  // Parses `bytes` and calls `on_data` for every event completed by them.
  void feed(std::string_view bytes, const DataHandler& on_data);
  // True while a line or an event has started but not ended.
  bool mid_event() const { return !line_.empty() || has_data_; }

 private:
  void line(std::string_view text, const DataHandler& on_data);
  std::string line_;  // the incomplete line carried over from the previous feed
  std::string data_;  // the data of the event being read
  bool has_data_ = false;
  bool skip_lf_ = false;  // the previous feed ended in CR
};

// Assembles chat.completion.chunk events. add() takes one event's data and returns the
// content delta it carries (std::nullopt for a chunk without content: the role, the
// finish_reason or the usage). Throws ModelError(bad_response) naming the chunk number and
// field for a chunk that is not JSON, reports an error object, has a malformed
// choices/delta/content/finish_reason/usage, or comes after [DONE].
class StreamAssembler {
 public:
  std::optional<std::string> add(std::string_view data);
  bool done() const { return done_; }              // "data: [DONE]" was read
  std::size_t chunks() const { return chunks_; }  // events read, [DONE] included

  // The non-streamed equivalent of what was read: {"id", "object": "chat.completion",
  // "created", "model", "choices": [{"index": 0, "message": {"role": "assistant", "content"},
  // "finish_reason"}], "usage" (when a chunk carried one)}.
  nlohmann::json body() const;
  // parse_chat_response_json(body()); ModelError(bad_response) unless done().
  ChatResponse response() const;

 private:
  std::string content_;
  nlohmann::json id_;
  nlohmann::json created_;
  nlohmann::json model_;
  nlohmann::json finish_reason_;
  nlohmann::json usage_;
  std::size_t chunks_ = 0;
  bool done_ = false;
};

}  // namespace aura::model
