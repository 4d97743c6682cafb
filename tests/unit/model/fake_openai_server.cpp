#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

#include <algorithm>
#include <deque>
#include <mutex>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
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
      } else {
        errors.push_back("unknown content part type " + type);
      }
    }
  }
  if (body.contains("response_format")) {
    const auto& format = body["response_format"];
    if (!format.is_object() || format.value("type", "") != "json_schema" || !format.contains("json_schema") ||
        !format["json_schema"].is_object() || !format["json_schema"].contains("name") ||
        !format["json_schema"]["name"].is_string() || !format["json_schema"].contains("schema") ||
        !format["json_schema"]["schema"].is_object() ||
        (format["json_schema"].contains("strict") && !format["json_schema"]["strict"].is_boolean())) {
      errors.push_back("response_format is not the nested json_schema form");
    }
  }
}

std::string completion_body(const nlohmann::json& request) {
  const std::string content = canned_content(request);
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

}  // namespace

Reply Reply::http_status(int status, std::string body, std::optional<std::string> retry_after) {
  Reply reply;
  reply.kind = Kind::status;
  reply.status = status;
  reply.body = std::move(body);
  reply.retry_after = std::move(retry_after);
  return reply;
}
Reply Reply::malformed_json() {
  Reply reply;
  reply.kind = Kind::malformed_json;
  return reply;
}
Reply Reply::missing_choices() {
  Reply reply;
  reply.kind = Kind::missing_choices;
  return reply;
}
Reply Reply::slow(std::chrono::milliseconds delay) {
  Reply reply;
  reply.kind = Kind::slow;
  reply.delay = delay;
  return reply;
}
Reply Reply::disconnect() {
  Reply reply;
  reply.kind = Kind::disconnect;
  return reply;
}
Reply Reply::hang_up() {
  Reply reply;
  reply.kind = Kind::hang_up;
  return reply;
}
Reply Reply::echo_authorization() {
  Reply reply;
  reply.kind = Kind::echo_authorization;
  reply.status = 401;
  return reply;
}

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

  Reply next_reply() {
    std::lock_guard lock(mutex);
    if (script.empty()) return Reply::canned();
    Reply reply = script.front();
    script.pop_front();
    return reply;
  }

  void accept();
};

namespace {

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, FakeOpenAIServer::Impl& server)
      : socket_(std::move(socket)), timer_(socket_.get_executor()), server_(server) {}

  void read() {
    parser_.emplace();
    parser_->body_limit(64u << 20);
    http::async_read(socket_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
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
      case Reply::Kind::canned: return respond(200, completion_body(body), std::nullopt);
      case Reply::Kind::status: return respond(reply.status, reply.body, reply.retry_after);
      case Reply::Kind::malformed_json: return respond(200, "{\"choices\": [{\"message\": {\"content\": \"x\"", std::nullopt);
      case Reply::Kind::missing_choices: return respond(200, "{\"id\": \"chatcmpl-test\", \"object\": \"chat.completion\"}", std::nullopt);
      case Reply::Kind::echo_authorization:
        return respond(401, nlohmann::json{{"error", {{"message", "invalid credentials: " + authorization}}}}.dump(),
                       std::nullopt);
      case Reply::Kind::slow: {
        timer_.expires_after(reply.delay);
        timer_.async_wait([self = shared_from_this(), body](beast::error_code wait_error) {
          if (wait_error) return self->close();
          self->respond(200, completion_body(body), std::nullopt);
        });
        return;
      }
      case Reply::Kind::disconnect: {
        auto partial = std::make_shared<std::string>(
            "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: 4000\r\n\r\n{\"choices\": [{\"mess");
        asio::async_write(socket_, asio::buffer(*partial),
                          [self = shared_from_this(), partial](beast::error_code, std::size_t) { self->close(); });
        return;
      }
      case Reply::Kind::hang_up: return close();
    }
  }

  void respond(int status, std::string body, std::optional<std::string> retry_after) {
    auto response = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), 11);
    response->set(http::field::server, "aura-fake-openai");
    response->set(http::field::content_type, "application/json");
    if (retry_after) response->set(http::field::retry_after, *retry_after);
    response->keep_alive(keep_alive_);
    response->body() = std::move(body);
    response->prepare_payload();
    http::async_write(socket_, *response, [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
      if (ec || !self->keep_alive_) return self->close();
      self->read();
    });
  }

  void close() {
    beast::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
  }

  tcp::socket socket_;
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
    std::make_shared<Session>(std::move(socket), *this)->read();
    accept();
  });
}

FakeOpenAIServer::FakeOpenAIServer() : FakeOpenAIServer(Options{}) {}

FakeOpenAIServer::FakeOpenAIServer(Options options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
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

std::string FakeOpenAIServer::base_url() const { return "http://127.0.0.1:" + std::to_string(port()) + "/v1"; }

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

namespace aura::test {

unsigned short closed_port() {
  asio::io_context io;
  tcp::acceptor acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  const unsigned short port = acceptor.local_endpoint().port();
  acceptor.close();
  return port;
}

}  // namespace aura::test
