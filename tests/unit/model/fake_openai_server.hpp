// A local HTTP/1.1 server that speaks the OpenAI chat-completions protocol, for tests.
//
// Listens on 127.0.0.1 with an ephemeral port (Boost.Beast, two I/O threads), over plain
// HTTP or, given a certificate, HTTPS. Every
// request is recorded, and its shape is checked: POST to the expected path, JSON content
// type, "Authorization: Bearer <expected key>" exactly when a key is expected, a JSON body
// with a "model" string and non-empty "messages", content parts of type text or image_url,
// image data URLs that decode (base64, then JPEG) to a real image, and a response_format in
// the nested {"type": "json_schema", "json_schema": {"name", "schema", "strict"}} form; with
// "strict": true its schema must keep OpenAI's strict subset (an object root; on every
// object schema additionalProperties false and every property required). A request with
// shape errors is answered 400 with the errors in the message.
//
// Replies follow a script (a queue; once empty, every request gets the canned answer): a
// canned chat completion whose content is a JSON object derived from the request (or, with
// Options::responder, whatever that function answers for the request: a scripted model), an HTTP
// status with optional Retry-After, malformed JSON, a body without choices, a slow answer,
// a disconnect in the middle of the body, a connection closed without an answer, or a 401
// that echoes the Authorization header back (a hostile server, for redaction tests).
//
// Audio parts {"type": "input_audio", "input_audio": {"data", "format": "wav"}} must hold
// base64 that decodes to a RIFF/WAVE file (decoded bytes kept in ReceivedRequest::audio).
// A request with "stream": true gets a canned (or responder) answer as server-sent events:
// Content-Type text/event-stream, chunked transfer, a role chunk, the content in deltas of
// Options::stream_delta_bytes (whole UTF-8 characters), a keep-alive comment, a
// finish_reason chunk, a usage chunk when stream_options.include_usage is true, then
// "data: [DONE]". Reply::stream_split writes that text in pieces of a few bytes (separate
// HTTP chunks, with pauses), Reply::stream_cut closes the connection after some deltas,
// Reply::stream_without_done ends the stream properly but never sends [DONE].
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace aura::test {

struct Reply {
  enum class Kind {
    canned, status, malformed_json, missing_choices, slow, disconnect, hang_up, echo_authorization,
    stream_split, stream_cut, stream_without_done
  };
  Kind kind = Kind::canned;
  int status = 200;
  std::string body;                        // for Kind::status
  std::optional<std::string> retry_after;  // Retry-After header value
  std::chrono::milliseconds delay{0};      // for Kind::slow; the pause between pieces for stream_split
  std::size_t count = 0;                   // stream_split: bytes per piece; stream_cut: deltas sent before the cut

  static Reply canned() { return {}; }
  static Reply http_status(int status, std::string body = "", std::optional<std::string> retry_after = std::nullopt);
  static Reply malformed_json();
  static Reply missing_choices();
  static Reply slow(std::chrono::milliseconds delay);
  static Reply disconnect();
  static Reply hang_up();
  static Reply echo_authorization();
  static Reply stream_split(std::size_t piece_bytes, std::chrono::milliseconds pause = std::chrono::milliseconds(1));
  static Reply stream_cut(std::size_t deltas_before_cut);
  static Reply stream_without_done();
};

// A certificate and its private key, PEM encoded.
struct TlsIdentity {
  std::string certificate_pem;
  std::string private_key_pem;
};

// A fresh self-signed certificate for 127.0.0.1 (EC P-256, SAN IP:127.0.0.1, valid one day).
TlsIdentity make_self_signed_identity();

struct ReceivedRequest {
  std::string method;
  std::string target;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  nlohmann::json json;                      // the parsed body (null when not JSON)
  std::vector<std::string> shape_errors;    // empty = the request is well formed
  std::vector<std::pair<int, int>> images;  // decoded image sizes (width, height), in order
  std::vector<std::vector<unsigned char>> audio;  // decoded input_audio files (WAV), in order
  std::chrono::steady_clock::time_point received;
};

// The canned answer's content for a request body (what the server puts into
// choices[0].message.content), so tests can predict it.
std::string canned_content(const nlohmann::json& request);

class FakeOpenAIServer {
 public:
  struct Options {
    std::string expected_key;                     // "" = no Authorization header allowed
    std::string path = "/v1/chat/completions";
    std::optional<TlsIdentity> tls;  // set: serve HTTPS with this identity
    // set: the canned answer's content is responder(request body) instead of canned_content.
    // Called on the server's I/O threads, one request at a time per connection.
    std::function<std::string(const nlohmann::json& request)> responder;
    std::size_t stream_delta_bytes = 5;  // the size of a streamed delta (rounded up to whole characters)

    static Options expecting_key(std::string key) {
      Options options;
      options.expected_key = std::move(key);
      return options;
    }
  };

  FakeOpenAIServer();
  explicit FakeOpenAIServer(Options options);
  ~FakeOpenAIServer();
  FakeOpenAIServer(const FakeOpenAIServer&) = delete;
  FakeOpenAIServer& operator=(const FakeOpenAIServer&) = delete;

  unsigned short port() const;
  std::string base_url() const;  // "http(s)://127.0.0.1:<port>/v1"

  void script(std::vector<Reply> replies);  // appended to the queue
  std::vector<ReceivedRequest> requests() const;
  std::size_t request_count() const;

  void stop();  // closes the listener and every connection; idempotent

  struct Impl;  // defined in the .cpp (public only so its connection sessions can name it)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::test
