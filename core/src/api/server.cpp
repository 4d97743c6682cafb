#include "aura/api/server.hpp"

#include <array>
#include <atomic>
#include <charconv>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <spdlog/spdlog.h>

namespace aura::api {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

constexpr std::chrono::milliseconds kCommandPoll{2};
constexpr std::chrono::seconds kStreamKeepAlive{15};
constexpr std::chrono::seconds kWriteTimeout{10};
constexpr std::chrono::seconds kDrainTimeout{2};
constexpr std::size_t kMaxDrainBytes = 1 << 20;

std::string_view view(beast::string_view s) { return {s.data(), s.size()}; }

struct Shared {
  Shared(Api& a, ServerOptions o) : api(a), options(std::move(o)) {}
  Api& api;
  ServerOptions options;
  std::atomic<std::size_t> connections{0};
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, std::shared_ptr<Shared> shared)
      : stream_(std::move(socket)), shared_(std::move(shared)), timer_(stream_.get_executor()) {
    ++shared_->connections;
  }
  ~Session() { --shared_->connections; }

  void start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      if (self->shared_->connections > self->shared_->options.max_connections) {
        self->send(error_reply(503, "too_many_connections",
                               "the server has " + std::to_string(self->shared_->options.max_connections) +
                                   " connections open; try again later"),
                   11, false);
        return;
      }
      self->read();
    });
  }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(shared_->options.max_header_bytes));
    parser_->body_limit(shared_->options.max_body_bytes);
    stream_.expires_after(shared_->options.idle_timeout);
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&Session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::body_limit) {
      return send(error_reply(413, "payload_too_large",
                              "the request body is larger than " + std::to_string(shared_->options.max_body_bytes) +
                                  " bytes"),
                  11, false);
    }
    if (ec == http::error::header_limit) {
      return send(error_reply(431, "headers_too_large",
                              "the request line and headers are larger than " +
                                  std::to_string(shared_->options.max_header_bytes) + " bytes"),
                  11, false);
    }
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == net::error::operation_aborted) {
      return close();
    }
    if (ec && ec.category() == http::make_error_code(http::error::bad_target).category()) {  // any other HTTP parse error
      return send(error_reply(400, "bad_request", "the request is not valid HTTP/1.1: " + ec.message()), 11, false);
    }
    if (ec) return;  // reset by the peer and the like: nothing to answer
    const auto& req = parser_->get();
    version_ = req.version();
    keep_alive_ = req.keep_alive();
    const Request request{view(req.method_string()), view(req.target()), view(req[http::field::authorization]),
                          view(req[http::field::content_type]), view(req.body())};
    if (req.method() == http::verb::get && request.target.substr(0, request.target.find('?')) == "/api/events") {
      return start_stream();
    }
    std::variant<Reply, PendingCommand> outcome;
    try {
      outcome = shared_->api.handle(request);
    } catch (const std::exception& e) {  // never let a bug take the I/O thread down
      spdlog::error("api: {} {}: {}", request.method, request.target, e.what());
      outcome = error_reply(500, "internal_error", e.what());
    }
    if (auto* reply = std::get_if<Reply>(&outcome)) return send(std::move(*reply), version_, keep_alive_);
    pending_ = std::move(std::get<PendingCommand>(outcome).result);
    deadline_ = std::chrono::steady_clock::now() + shared_->options.command_timeout;
    await_command();
  }

  // The cycle takes commands at the start of each cycle; poll the future on a timer so
  // the I/O thread is never blocked.
  void await_command() {
    if (pending_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      try {
        return send(command_reply(pending_.get()), version_, keep_alive_);
      } catch (const std::exception& e) {  // a broken promise
        return send(error_reply(500, "internal_error", e.what()), version_, keep_alive_);
      }
    }
    if (std::chrono::steady_clock::now() >= deadline_) {
      return send(error_reply(504, "timeout",
                              "the cycle did not take the command within " +
                                  std::to_string(shared_->options.command_timeout.count()) +
                                  " ms; it may still be carried out"),
                  version_, keep_alive_);
    }
    timer_.expires_after(kCommandPoll);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->await_command();
    });
  }

  void send(Reply reply, unsigned version, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(reply.status), version);
    res->set(http::field::server, "aura-host");
    res->set(http::field::content_type, reply.content_type);
    res->set("X-Content-Type-Options", "nosniff");
    for (const auto& [name, value] : reply.headers) res->set(name, value);
    res->keep_alive(keep_alive);
    res->body() = std::move(reply.body);
    res->prepare_payload();
    stream_.expires_after(kWriteTimeout);
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (!res->keep_alive()) return self->close();
      self->read();
    });
  }

  // Half-closes, then reads (and drops) what the peer still sends until it closes: closing
  // with unread input would reset the connection, and the peer could lose the answer it
  // has not read yet (e.g. a 413 sent before the oversized body was read).
  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    drain();
  }

  void drain() {
    if (drained_ > kMaxDrainBytes) return;
    stream_.expires_after(kDrainTimeout);
    stream_.async_read_some(net::buffer(discard_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) return;
      self->drained_ += n;
      self->drain();
    });
  }

  // ---- GET /api/events: Server-Sent Events -------------------------------------------

  void start_stream() {
    std::string head = "HTTP/1.1 200 OK\r\nServer: aura-host\r\nContent-Type: text/event-stream\r\n"
                       "Cache-Control: no-cache\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\n\r\n"
                       "retry: 1000\n\n";
    write_stream(std::move(head));
  }

  void write_stream(std::string text) {
    auto buffer = std::make_shared<std::string>(std::move(text));
    stream_.expires_after(kWriteTimeout);
    net::async_write(stream_, net::buffer(*buffer), [self = shared_from_this(), buffer](beast::error_code ec, std::size_t) {
      if (ec) return;
      self->last_write_ = std::chrono::steady_clock::now();
      self->timer_.expires_after(self->shared_->options.stream_period);
      self->timer_.async_wait([self](beast::error_code wait_ec) {
        if (!wait_ec) self->stream_tick();
      });
    });
  }

  void stream_tick() {
    std::string update;
    try {
      update = shared_->api.stream_update();
    } catch (const std::exception& e) {
      spdlog::error("api: event stream: {}", e.what());
      return close();
    }
    if (update != last_update_) {
      last_update_ = update;
      return write_stream("event: update\ndata: " + update + "\n\n");
    }
    if (std::chrono::steady_clock::now() - last_write_ >= kStreamKeepAlive) return write_stream(": keep-alive\n\n");
    timer_.expires_after(shared_->options.stream_period);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->stream_tick();
    });
  }

  beast::tcp_stream stream_;
  std::shared_ptr<Shared> shared_;
  net::steady_timer timer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  unsigned version_ = 11;
  bool keep_alive_ = true;
  std::future<runtime::CommandResult> pending_;
  std::chrono::steady_clock::time_point deadline_;
  std::chrono::steady_clock::time_point last_write_;
  std::string last_update_;
  std::array<char, 4096> discard_{};
  std::size_t drained_ = 0;
};

}  // namespace

std::pair<std::string, std::uint16_t> parse_listen_address(const std::string& spec) {
  std::string host = "127.0.0.1";
  std::string port_text = spec;
  if (!spec.empty() && spec.front() == '[') {
    const auto close = spec.find(']');
    if (close == std::string::npos || close + 1 >= spec.size() || spec[close + 1] != ':')
      throw std::invalid_argument("--http " + spec + ": expected [IPv6]:PORT");
    host = spec.substr(1, close - 1);
    port_text = spec.substr(close + 2);
  } else if (const auto colon = spec.rfind(':'); colon != std::string::npos) {
    if (colon > 0) host = spec.substr(0, colon);
    port_text = spec.substr(colon + 1);
  }
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (port_text.empty() || ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535)
    throw std::invalid_argument("--http " + spec + ": found port \"" + port_text +
                                "\", expected HOST:PORT, :PORT or PORT with PORT in 0..65535");
  boost::system::error_code bad;
  net::ip::make_address(host, bad);
  if (bad) throw std::invalid_argument("--http " + spec + ": \"" + host + "\" is not an IP address (e.g. 127.0.0.1, ::1, 0.0.0.0)");
  return {host, static_cast<std::uint16_t>(port)};
}

std::string generate_token() {
  std::random_device device;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t word = device();
    for (int nibble = 0; nibble < 8; nibble += 2) {
      const auto byte = static_cast<unsigned>((word >> (nibble * 4)) & 0xff);
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    }
  }
  return out;
}

struct Server::Impl {
  std::shared_ptr<Shared> shared;
  net::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::vector<std::thread> threads;

  Impl(Api& api, ServerOptions options) : shared(std::make_shared<Shared>(api, std::move(options))) {
    const auto& o = shared->options;
    boost::system::error_code ec;
    const auto address = net::ip::make_address(o.address, ec);
    if (ec) throw std::runtime_error("api: \"" + o.address + "\" is not an IP address");
    const tcp::endpoint endpoint(address, o.port);
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec)
      throw std::runtime_error("api: cannot listen on " + o.address + ":" + std::to_string(o.port) + ": " + ec.message());
    accept();
    for (unsigned i = 0; i < std::max(1u, o.threads); ++i) threads.emplace_back([this] { ioc.run(); });
  }

  ~Impl() {
    ioc.stop();
    for (auto& t : threads) t.join();
  }

  void accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (ec) spdlog::warn("api: accept failed: {}", ec.message());
      else std::make_shared<Session>(std::move(socket), shared)->start();
      accept();
    });
  }
};

Server::Server(Api& api, ServerOptions options) : impl_(std::make_unique<Impl>(api, std::move(options))) {}

Server::~Server() = default;

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

std::string Server::url() const {
  const auto endpoint = impl_->acceptor.local_endpoint();
  const std::string host = endpoint.address().is_v6() ? "[" + endpoint.address().to_string() + "]" : endpoint.address().to_string();
  return "http://" + host + ":" + std::to_string(endpoint.port()) + "/";
}

}  // namespace aura::api
