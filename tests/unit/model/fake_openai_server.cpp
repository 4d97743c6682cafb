#include "fake_openai_server.hpp"
#include "model_test_support.hpp"

#include <algorithm>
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
  std::optional<asio::ssl::context> tls;  // set for an HTTPS server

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
      case Reply::Kind::canned: return respond(200, completion_body(body), std::nullopt);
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
          self->respond(200, completion_body(body), std::nullopt);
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

namespace aura::test {

unsigned short closed_port() {
  asio::io_context io;
  tcp::acceptor acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  const unsigned short port = acceptor.local_endpoint().port();
  acceptor.close();
  return port;
}

}  // namespace aura::test

namespace aura::test {

TlsIdentity make_self_signed_identity() {
  EVP_PKEY* key = EVP_EC_gen("P-256");
  X509* certificate = X509_new();
  if (!key || !certificate) throw std::runtime_error("OpenSSL could not create a key or certificate");
  X509_set_version(certificate, 2);
  ASN1_INTEGER_set(X509_get_serialNumber(certificate), 1);
  X509_gmtime_adj(X509_getm_notBefore(certificate), -3600);
  X509_gmtime_adj(X509_getm_notAfter(certificate), 24 * 3600);
  X509_set_pubkey(certificate, key);
  X509_NAME* name = X509_get_subject_name(certificate);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("127.0.0.1"), -1, -1, 0);
  X509_set_issuer_name(certificate, name);
  X509V3_CTX context;
  X509V3_set_ctx_nodb(&context);
  X509V3_set_ctx(&context, certificate, certificate, nullptr, nullptr, 0);
  for (const auto& [nid, value] : {std::pair{NID_subject_alt_name, "IP:127.0.0.1"}, std::pair{NID_basic_constraints, "critical,CA:TRUE"}}) {
    X509_EXTENSION* extension = X509V3_EXT_conf_nid(nullptr, &context, nid, value);
    X509_add_ext(certificate, extension, -1);
    X509_EXTENSION_free(extension);
  }
  X509_sign(certificate, key, EVP_sha256());
  const auto to_pem = [](auto write) {
    BIO* bio = BIO_new(BIO_s_mem());
    write(bio);
    char* data = nullptr;
    const long length = BIO_get_mem_data(bio, &data);
    std::string text(data, static_cast<std::size_t>(length));
    BIO_free(bio);
    return text;
  };
  TlsIdentity identity;
  identity.certificate_pem = to_pem([&](BIO* bio) { PEM_write_bio_X509(bio, certificate); });
  identity.private_key_pem = to_pem([&](BIO* bio) { PEM_write_bio_PrivateKey(bio, key, nullptr, nullptr, 0, nullptr, nullptr); });
  X509_free(certificate);
  EVP_PKEY_free(key);
  return identity;
}

}  // namespace aura::test
