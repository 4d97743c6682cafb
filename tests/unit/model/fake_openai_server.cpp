#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509v3.h>
#include <opencv2/imgcodecs.hpp>

namespace aura::test {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

// The server's own base64 decoder, independent of the client's codec under test.
std::optional<std::vector<unsigned char>> decode_base64(const std::string& text) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  if (text.size() % 4 != 0) return std::nullopt;
  std::vector<unsigned char> out;
  unsigned int accumulator = 0;
  int bits = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '=') {
      if (i + 2 < text.size()) return std::nullopt;
      continue;
    }
    const auto at = alphabet.find(text[i]);
    if (at == std::string::npos) return std::nullopt;
    accumulator = (accumulator << 6) | static_cast<unsigned int>(at);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((accumulator >> bits) & 0xFF));
    }
  }
  return out;
}

// OpenAI's structured-output rules for "strict": true, which its API enforces by refusing the
// request: the root is an object schema; every object schema sets additionalProperties to
// false and lists every key of its properties in required. Recurses into properties, items,
// anyOf and $defs. `at` is the JSON pointer of `schema` inside the response_format schema.
void check_strict_schema(const nlohmann::json& schema, const std::string& at, std::vector<std::string>& errors) {
  if (!schema.is_object()) return;
  bool object = false;
  if (const auto type = schema.find("type"); type != schema.end()) {
    object = type->is_string() ? *type == "object"
                               : type->is_array() && std::find(type->begin(), type->end(), "object") != type->end();
  }
  if (at.empty() && !object) errors.push_back("strict schema: the root must be of type object");
  if (object) {
    const std::string where = at.empty() ? "/" : at;
    if (!schema.contains("additionalProperties") || schema["additionalProperties"] != false)
      errors.push_back("strict schema " + where + ": additionalProperties must be false");
    const auto properties = schema.find("properties");
    const auto required = schema.find("required");
    if (properties != schema.end() && properties->is_object()) {
      for (const auto& [key, sub] : properties->items()) {
        const bool listed = required != schema.end() && required->is_array() &&
                            std::find(required->begin(), required->end(), key) != required->end();
        if (!listed) errors.push_back("strict schema " + where + ": required must list every property, missing '" + key + "'");
      }
    }
  }
  if (const auto properties = schema.find("properties"); properties != schema.end() && properties->is_object())
    for (const auto& [key, sub] : properties->items()) check_strict_schema(sub, at + "/properties/" + key, errors);
  if (const auto items = schema.find("items"); items != schema.end()) check_strict_schema(*items, at + "/items", errors);
  if (const auto any = schema.find("anyOf"); any != schema.end() && any->is_array())
    for (std::size_t i = 0; i < any->size(); ++i) check_strict_schema((*any)[i], at + "/anyOf/" + std::to_string(i), errors);
  if (const auto defs = schema.find("$defs"); defs != schema.end() && defs->is_object())
    for (const auto& [key, sub] : defs->items()) check_strict_schema(sub, at + "/$defs/" + key, errors);
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

void check_shape(ReceivedRequest& request, const FakeOpenAIServer::Options& options) {
  auto& errors = request.shape_errors;
  if (request.method != "POST") errors.push_back("method " + request.method + ", expected POST");
  if (request.target != options.path) errors.push_back("path " + request.target + ", expected " + options.path);
  const auto content_type = request.headers.find("content-type");
  if (content_type == request.headers.end() || content_type->second.rfind("application/json", 0) != 0)
    errors.push_back("content-type is not application/json");
  const auto authorization = request.headers.find("authorization");
  if (options.expected_key.empty()) {
    if (authorization != request.headers.end()) errors.push_back("unexpected Authorization header");
  } else if (authorization == request.headers.end() || authorization->second != "Bearer " + options.expected_key) {
    errors.push_back("missing or wrong bearer token");
  }
  request.json = nlohmann::json::parse(request.body, nullptr, false);
  if (request.json.is_discarded()) {
    request.json = nullptr;
    errors.push_back("body is not JSON");
    return;
  }
  const nlohmann::json& body = request.json;
  if (!body.is_object()) {
    errors.push_back("body is not an object");
    return;
  }
  if (!body.contains("model") || !body["model"].is_string() || body["model"].get<std::string>().empty())
    errors.push_back("model missing");
  if (!body.contains("messages") || !body["messages"].is_array() || body["messages"].empty()) {
    errors.push_back("messages missing or empty");
    return;
  }
  for (const auto& message : body["messages"]) {
    if (!message.is_object() || !message.contains("role") || !message["role"].is_string()) {
      errors.push_back("message without role");
      continue;
    }
    if (!message.contains("content")) {
      errors.push_back("message without content");
      continue;
    }
    const auto& content = message["content"];
    if (content.is_string()) continue;
    if (!content.is_array()) {
      errors.push_back("content neither string nor array");
      continue;
    }
    for (const auto& part : content) {
      const std::string type = part.value("type", "");
      if (type == "text") {
        if (!part.contains("text") || !part["text"].is_string()) errors.push_back("text part without text");
      } else if (type == "image_url") {
        if (!part.contains("image_url") || !part["image_url"].is_object() || !part["image_url"].contains("url") ||
            !part["image_url"]["url"].is_string()) {
          errors.push_back("image_url part without image_url.url");
          continue;
        }
        const std::string url = part["image_url"]["url"];
        const std::string prefix = "data:image/jpeg;base64,";
        if (url.rfind(prefix, 0) != 0) {
          errors.push_back("image url is not a JPEG data URL");
          continue;
        }
        const auto bytes = decode_base64(url.substr(prefix.size()));
        if (!bytes || bytes->size() < 4 || (*bytes)[0] != 0xFF || (*bytes)[1] != 0xD8) {
          errors.push_back("image data is not base64 JPEG");
          continue;
        }
        const cv::Mat image = cv::imdecode(*bytes, cv::IMREAD_UNCHANGED);
        if (image.empty()) {
          errors.push_back("image data does not decode");
          continue;
        }
        request.images.emplace_back(image.cols, image.rows);
      } else if (type == "input_audio") {
        if (!part.contains("input_audio") || !part["input_audio"].is_object() || !part["input_audio"].contains("data") ||
            !part["input_audio"]["data"].is_string()) {
          errors.push_back("input_audio part without input_audio.data");
          continue;
        }
        if (part["input_audio"].value("format", "") != "wav") {
          errors.push_back("input_audio format is not wav");
          continue;
        }
        const auto bytes = decode_base64(part["input_audio"]["data"].get<std::string>());
        if (!bytes || bytes->size() < 44 || std::memcmp(bytes->data(), "RIFF", 4) != 0 ||
            std::memcmp(bytes->data() + 8, "WAVE", 4) != 0) {
          errors.push_back("input_audio data is not base64 of a RIFF/WAVE file");
          continue;
        }
        request.audio.push_back(*bytes);
      } else {
        errors.push_back("unknown content part type " + type);
      }
    }
  }
  if (body.contains("stream") && !body["stream"].is_boolean()) errors.push_back("stream is not a boolean");
  if (body.contains("stream_options") && !body["stream_options"].is_object()) errors.push_back("stream_options is not an object");
  if (body.contains("response_format")) {
    const auto& format = body["response_format"];
    if (!format.is_object() || format.value("type", "") != "json_schema" || !format.contains("json_schema") ||
        !format["json_schema"].is_object() || !format["json_schema"].contains("name") ||
        !format["json_schema"]["name"].is_string() || !format["json_schema"].contains("schema") ||
        !format["json_schema"]["schema"].is_object() ||
        (format["json_schema"].contains("strict") && !format["json_schema"]["strict"].is_boolean())) {
      errors.push_back("response_format is not the nested json_schema form");
    } else if (format["json_schema"].value("strict", false)) {
      check_strict_schema(format["json_schema"]["schema"], "", errors);
    }
  }
}

std::string completion_body(const nlohmann::json& request, const std::string& content) {
  const long long prompt = static_cast<long long>(request.dump().size() / 4);
  const long long completion = static_cast<long long>(content.size() / 4);
  return nlohmann::json{{"id", "chatcmpl-test"},
                        {"object", "chat.completion"},
                        {"created", 1700000000},
                        {"model", request.value("model", "")},
                        {"choices",
                         {{{"index", 0},
                           {"message", {{"role", "assistant"}, {"content", content}}},
                           {"finish_reason", "stop"}}}},
                        {"usage",
                         {{"prompt_tokens", prompt}, {"completion_tokens", completion}, {"total_tokens", prompt + completion}}}}
      .dump();
}

bool wants_stream(const nlohmann::json& request) {
  return request.is_object() && request.contains("stream") && request["stream"] == true;
}

// The events of a streamed answer; content deltas are marked so a cut can count them.
struct StreamEvents {
  std::vector<std::string> events;
  std::vector<bool> is_delta;
};

StreamEvents stream_events(const nlohmann::json& request, const std::string& content, std::size_t delta_bytes) {
  StreamEvents out;
  const auto chunk = [&](nlohmann::json delta, nlohmann::json finish) {
    return "data: " +
           nlohmann::json{{"id", "chatcmpl-test"},
                          {"object", "chat.completion.chunk"},
                          {"created", 1700000000},
                          {"model", request.value("model", "")},
                          {"choices", {{{"index", 0}, {"delta", std::move(delta)}, {"finish_reason", std::move(finish)}}}}}
               .dump() +
           "\n\n";
  };
  const auto add = [&](std::string event, bool delta) {
    out.events.push_back(std::move(event));
    out.is_delta.push_back(delta);
  };
  add(chunk({{"role", "assistant"}, {"content", ""}}, nullptr), false);
  for (std::size_t at = 0; at < content.size();) {
    std::size_t end = std::min(content.size(), at + std::max<std::size_t>(1, delta_bytes));
    while (end < content.size() && (static_cast<unsigned char>(content[end]) & 0xC0) == 0x80) ++end;
    add(chunk({{"content", content.substr(at, end - at)}}, nullptr), true);
    if (at == 0) add(": keep-alive\n\n", false);
    at = end;
  }
  add(chunk(nlohmann::json::object(), "stop"), false);
  if (request.contains("stream_options") && request["stream_options"].value("include_usage", false)) {
    const long long prompt = static_cast<long long>(request.dump().size() / 4);
    const long long completion = static_cast<long long>(content.size() / 4);
    add("data: " +
            nlohmann::json{{"id", "chatcmpl-test"},
                           {"object", "chat.completion.chunk"},
                           {"created", 1700000000},
                           {"model", request.value("model", "")},
                           {"choices", nlohmann::json::array()},
                           {"usage",
                            {{"prompt_tokens", prompt}, {"completion_tokens", completion}, {"total_tokens", prompt + completion}}}}
                .dump() +
            "\n\n",
        false);
  }
  add("data: [DONE]\n\n", false);
  return out;
}

std::string http_chunk(const std::string& data) {
  char size[32];
  std::snprintf(size, sizeof size, "%zx\r\n", data.size());
  return size + data + "\r\n";
}

}  // namespace

std::string canned_content(const nlohmann::json& request) {
  std::size_t images = 0;
  if (request.contains("messages") && request["messages"].is_array()) {
    for (const auto& message : request["messages"]) {
      if (!message.contains("content") || !message["content"].is_array()) continue;
      for (const auto& part : message["content"]) images += part.value("type", "") == "image_url" ? 1 : 0;
    }
  }
  const std::string messages = request.contains("messages") ? request["messages"].dump() : "";
  return nlohmann::json{{"model", request.value("model", "")},
                        {"messages", request.contains("messages") ? request["messages"].size() : 0},
                        {"images", images},
                        {"structured", request.contains("response_format")},
                        {"digest", std::to_string(fnv1a(messages))}}
      .dump();
}

struct FakeOpenAIServer::Impl {
  Options options;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::vector<std::thread> threads;
  mutable std::mutex mutex;
  std::deque<Reply> script;
  std::vector<ReceivedRequest> requests;
  bool stopped = false;
  unsigned short port = 0;
  std::optional<asio::ssl::context> tls;  // set for an HTTPS server

  Reply next_reply() {
    std::lock_guard lock(mutex);
    if (script.empty()) return Reply::canned();
    Reply reply = script.front();
    script.pop_front();
    return reply;
  }

  std::string content_for(const nlohmann::json& request) const {
    return options.responder ? options.responder(request) : canned_content(request);
  }

  void accept();
};

namespace {

// One connection; Stream is tcp::socket (HTTP) or ssl::stream<tcp::socket> (HTTPS).
template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
 public:
  template <class... StreamArgs>
  Session(FakeOpenAIServer::Impl& server, StreamArgs&&... stream_args)
      : stream_(std::forward<StreamArgs>(stream_args)...), timer_(stream_.get_executor()), server_(server) {}

  void start() {
    if constexpr (std::is_same_v<Stream, tcp::socket>) {
      read();
    } else {
      stream_.async_handshake(asio::ssl::stream_base::server, [self = this->shared_from_this()](beast::error_code ec) {
        if (ec) return self->close();
        self->read();
      });
    }
  }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(64u << 20);
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) return close();
    const auto& message = parser_->get();
    ReceivedRequest request;
    request.method = std::string(message.method_string());
    request.target = std::string(message.target());
    for (const auto& field : message) {
      std::string name(field.name_string());
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
      request.headers[name] = std::string(field.value());
    }
    request.body = message.body();
    request.received = std::chrono::steady_clock::now();
    check_shape(request, server_.options);
    keep_alive_ = message.keep_alive();
    const std::vector<std::string> errors = request.shape_errors;
    const nlohmann::json body = request.json;
    const std::string authorization = request.headers.count("authorization") ? request.headers["authorization"] : "";
    {
      std::lock_guard lock(server_.mutex);
      server_.requests.push_back(std::move(request));
    }
    const Reply reply = server_.next_reply();
    if (!errors.empty()) {
      std::string text;
      for (const auto& error : errors) text += (text.empty() ? "" : "; ") + error;
      return respond(400, nlohmann::json{{"error", {{"message", "bad request shape: " + text}}}}.dump(), std::nullopt);
    }
    switch (reply.kind) {
      case Reply::Kind::canned:
      case Reply::Kind::stream_split:
      case Reply::Kind::stream_cut:
      case Reply::Kind::stream_without_done: return answer(body, reply);
      case Reply::Kind::status: return respond(reply.status, reply.body, reply.retry_after);
      case Reply::Kind::malformed_json: return respond(200, "{\"choices\": [{\"message\": {\"content\": \"x\"", std::nullopt);
      case Reply::Kind::missing_choices: return respond(200, "{\"id\": \"chatcmpl-test\", \"object\": \"chat.completion\"}", std::nullopt);
      case Reply::Kind::echo_authorization:
        return respond(401, nlohmann::json{{"error", {{"message", "invalid credentials: " + authorization}}}}.dump(),
                       std::nullopt);
      case Reply::Kind::slow: {
        timer_.expires_after(reply.delay);
        timer_.async_wait([self = this->shared_from_this(), body](beast::error_code wait_error) {
          if (wait_error) return self->close();
          self->answer(body, Reply::canned());
        });
        return;
      }
      case Reply::Kind::disconnect: {
        auto partial = std::make_shared<std::string>(
            "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: 4000\r\n\r\n{\"choices\": [{\"mess");
        asio::async_write(stream_, asio::buffer(*partial),
                          [self = this->shared_from_this(), partial](beast::error_code, std::size_t) { self->close(); });
        return;
      }
      case Reply::Kind::hang_up: return close();
    }
  }

  // The completion for `body`: one JSON body, or server-sent events for "stream": true.
  void answer(const nlohmann::json& body, const Reply& reply) {
    const std::string content = server_.content_for(body);
    if (!wants_stream(body)) return respond(200, completion_body(body, content), std::nullopt);
    const StreamEvents plan = stream_events(body, content, server_.options.stream_delta_bytes);
    auto pieces = std::make_shared<std::vector<std::string>>();
    pieces->push_back(std::string("HTTP/1.1 200 OK\r\nServer: aura-fake-openai\r\nContent-Type: text/event-stream\r\n"
                                  "Cache-Control: no-cache\r\nTransfer-Encoding: chunked\r\n") +
                      (keep_alive_ ? "" : "Connection: close\r\n") + "\r\n");
    bool finish = true;
    std::chrono::milliseconds pause{0};
    if (reply.kind == Reply::Kind::stream_split) {
      std::string text;
      for (const auto& event : plan.events) text += event;
      for (std::size_t at = 0; at < text.size(); at += std::max<std::size_t>(1, reply.count))
        pieces->push_back(http_chunk(text.substr(at, std::max<std::size_t>(1, reply.count))));
      pause = reply.delay;
    } else {
      std::size_t deltas = 0;
      for (std::size_t i = 0; i < plan.events.size(); ++i) {
        if (reply.kind == Reply::Kind::stream_cut && plan.is_delta[i] && deltas == reply.count) {
          finish = false;  // the connection closes here, without the terminating chunk
          break;
        }
        if (reply.kind == Reply::Kind::stream_without_done && i + 1 == plan.events.size()) break;
        deltas += plan.is_delta[i] ? 1 : 0;
        pieces->push_back(http_chunk(plan.events[i]));
      }
      if (reply.kind == Reply::Kind::stream_cut) pause = std::chrono::milliseconds(20);  // the client sees the deltas first
    }
    if (finish) pieces->push_back("0\r\n\r\n");
    write_pieces(pieces, 0, finish, pause);
  }

  void write_pieces(std::shared_ptr<std::vector<std::string>> pieces, std::size_t index, bool finish,
                    std::chrono::milliseconds pause) {
    if (index == pieces->size()) {
      if (!finish || !keep_alive_) return close();
      return read();
    }
    asio::async_write(stream_, asio::buffer((*pieces)[index]),
                      [self = this->shared_from_this(), pieces, index, finish, pause](beast::error_code ec, std::size_t) {
                        if (ec) return self->close();
                        if (pause.count() == 0) return self->write_pieces(pieces, index + 1, finish, pause);
                        self->timer_.expires_after(pause);
                        self->timer_.async_wait([self, pieces, index, finish, pause](beast::error_code wait_error) {
                          if (wait_error) return self->close();
                          self->write_pieces(pieces, index + 1, finish, pause);
                        });
                      });
  }

  void respond(int status, std::string body, std::optional<std::string> retry_after) {
    auto response = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), 11);
    response->set(http::field::server, "aura-fake-openai");
    response->set(http::field::content_type, "application/json");
    if (retry_after) response->set(http::field::retry_after, *retry_after);
    response->keep_alive(keep_alive_);
    response->body() = std::move(body);
    response->prepare_payload();
    http::async_write(stream_, *response, [self = this->shared_from_this(), response](beast::error_code ec, std::size_t) {
      if (ec || !self->keep_alive_) return self->close();
      self->read();
    });
  }

  void close() {
    beast::error_code ignored;
    auto& socket = beast::get_lowest_layer(stream_);
    socket.shutdown(tcp::socket::shutdown_both, ignored);
    socket.close(ignored);
  }

  Stream stream_;
  asio::steady_timer timer_;
  FakeOpenAIServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool keep_alive_ = true;
};

}  // namespace

void FakeOpenAIServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // the acceptor was closed
    if (tls) {
      std::make_shared<Session<asio::ssl::stream<tcp::socket>>>(*this, std::move(socket), *tls)->start();
    } else {
      std::make_shared<Session<tcp::socket>>(*this, std::move(socket))->start();
    }
    accept();
  });
}

FakeOpenAIServer::FakeOpenAIServer() : FakeOpenAIServer(Options{}) {}

FakeOpenAIServer::FakeOpenAIServer(Options options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  if (impl_->options.tls) {
    auto& context = impl_->tls.emplace(asio::ssl::context::tls_server);
    context.use_certificate_chain(asio::buffer(impl_->options.tls->certificate_pem));
    context.use_private_key(asio::buffer(impl_->options.tls->private_key_pem), asio::ssl::context::pem);
  }
  const tcp::endpoint endpoint(asio::ip::make_address("127.0.0.1"), 0);
  impl_->acceptor.open(endpoint.protocol());
  impl_->acceptor.set_option(asio::socket_base::reuse_address(true));
  impl_->acceptor.bind(endpoint);
  impl_->acceptor.listen();
  impl_->port = impl_->acceptor.local_endpoint().port();
  impl_->accept();
  for (int i = 0; i < 2; ++i) impl_->threads.emplace_back([this] { impl_->io.run(); });
}

FakeOpenAIServer::~FakeOpenAIServer() { stop(); }

unsigned short FakeOpenAIServer::port() const { return impl_->port; }

std::string FakeOpenAIServer::base_url() const {
  return std::string(impl_->tls ? "https" : "http") + "://127.0.0.1:" + std::to_string(port()) + "/v1";
}

void FakeOpenAIServer::script(std::vector<Reply> replies) {
  std::lock_guard lock(impl_->mutex);
  for (auto& reply : replies) impl_->script.push_back(std::move(reply));
}

std::vector<ReceivedRequest> FakeOpenAIServer::requests() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->requests;
}

std::size_t FakeOpenAIServer::request_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->requests.size();
}

void FakeOpenAIServer::stop() {
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->stopped) return;
    impl_->stopped = true;
  }
  impl_->io.stop();
  for (auto& thread : impl_->threads) thread.join();
  beast::error_code ignored;
  impl_->acceptor.close(ignored);
}

}  // namespace aura::test
