#include "aura/api/server.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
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

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  return out;
}

class Session;

struct Client {
  std::size_t connections = 0, streams = 0;
};

struct Shared {
  Shared(Service s, ServerOptions o) : service(std::move(s)), options(std::move(o)) {}
  Service service;
  ServerOptions options;
  std::vector<std::string> hosts;  // accepted Host values, lower case (set once, after bind)
  std::string port_suffix;         // ":PORT"
  bool any_ip_host = false;        // bound to 0.0.0.0 or ::, so any IP literal with the port
  std::mutex mutex;                // guards the members below
  std::size_t connections = 0, streams = 0;
  std::map<std::string, Client> clients;  // by source address
  std::deque<std::weak_ptr<Session>> overflow;  // over-limit connections, oldest first

  // DNS rebinding: a page of another origin that resolves its own name to this address
  // still sends its own name as Host. An IP literal is no such name.
  bool host_allowed(std::string_view host) const {
    const std::string h = lowercase(host);
    if (std::find(hosts.begin(), hosts.end(), h) != hosts.end()) return true;
    if (!any_ip_host || h.size() <= port_suffix.size() || h.substr(h.size() - port_suffix.size()) != port_suffix)
      return false;
    std::string name = h.substr(0, h.size() - port_suffix.size());
    if (name.size() > 2 && name.front() == '[' && name.back() == ']') name = name.substr(1, name.size() - 2);
    boost::system::error_code bad;
    net::ip::make_address(name, bad);
    return !bad;
  }
};

Reply full_reply(const ServerOptions& o) {
  return error_reply(503, "too_many_connections",
                     "the server has " + std::to_string(o.max_connections) + " connections open (at most " +
                         std::to_string(o.max_connections_per_client) +
                         " per client); only an authenticated POST is served now; try again later");
}

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, std::shared_ptr<Shared> shared)
      : stream_(std::move(socket)), shared_(std::move(shared)), timer_(stream_.get_executor()) {
    beast::error_code ec;
    const auto remote = stream_.socket().remote_endpoint(ec);
    client_ = ec ? std::string("?") : remote.address().to_string();
    std::lock_guard lock(shared_->mutex);
    ++shared_->connections;
    ++shared_->clients[client_].connections;
  }
  ~Session() {
    std::lock_guard lock(shared_->mutex);
    --shared_->connections;
    auto it = shared_->clients.find(client_);
    --it->second.connections;
    if (streaming_) {
      --shared_->streams;
      --it->second.streams;
    }
    if (it->second.connections == 0) shared_->clients.erase(it);
  }

  void start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      self->overflow_ = self->enter_overflow();
      self->read();
    });
  }

  // Closes the connection (an over-limit one evicted by a newer one); on its strand.
  void evict() {
    net::post(stream_.get_executor(), [self = shared_from_this()] { self->stream_.close(); });
  }

 private:
  // Over a limit? Then this connection takes an overflow slot, closing the oldest one
  // when they are all taken.
  bool enter_overflow() {
    std::shared_ptr<Session> evicted;
    {
      std::lock_guard lock(shared_->mutex);
      const auto& o = shared_->options;
      if (shared_->connections <= o.max_connections &&
          shared_->clients[client_].connections <= o.max_connections_per_client)
        return false;
      auto& queue = shared_->overflow;
      std::erase_if(queue, [](const std::weak_ptr<Session>& s) { return s.expired(); });
      queue.push_back(weak_from_this());
      if (queue.size() > std::max<std::size_t>(o.overflow_slots, 1)) {
        evicted = queue.front().lock();
        queue.pop_front();
      }
    }
    if (evicted) evicted->evict();
    return true;
  }

  void leave_overflow() {
    std::lock_guard lock(shared_->mutex);
    // owner_before, not lock(): a locked copy could be another session's last owner and
    // destroy it here, under the mutex its destructor takes
    const std::weak_ptr<Session> self = weak_from_this();
    std::erase_if(shared_->overflow, [&self](const std::weak_ptr<Session>& s) {
      return s.expired() || (!s.owner_before(self) && !self.owner_before(s));
    });
  }

  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(shared_->options.max_header_bytes));
    parser_->body_limit(shared_->options.max_body_bytes);
    stream_.expires_after(overflow_ ? shared_->options.overflow_timeout : shared_->options.idle_timeout);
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
    if (overflow_) leave_overflow();  // read in time: no longer evictable
    const auto& req = parser_->get();
    version_ = req.version();
    keep_alive_ = req.keep_alive() && !overflow_;  // an over-limit connection serves one request
    if (auto refusal = check_host(req)) return send(std::move(*refusal), version_, false);
    const Request request{view(req.method_string()), view(req.target()), view(req[http::field::authorization]),
                          view(req[http::field::content_type]), view(req.body()), view(req[http::field::cookie]), {}};
    const Service& service = shared_->service;
    if (overflow_ &&
        !(req.method() == http::verb::post && service.authorized && service.authorized(request.authorization)))
      return send(full_reply(shared_->options), version_, false);
    if (service.stream_update && req.method() == http::verb::get &&
        request.target.substr(0, request.target.find('?')) == "/api/events")
      return start_stream(request);
    std::variant<Reply, PendingCommand> outcome;
    try {
      outcome = service.handle(request);
    } catch (const std::exception& e) {  // never let a bug take the I/O thread down
      spdlog::error("api: {} {}: {}", request.method, request.target, e.what());
      outcome = error_reply(500, "internal_error", e.what());
    }
    if (auto* reply = std::get_if<Reply>(&outcome)) return send(std::move(*reply), version_, keep_alive_);
    pending_ = std::move(std::get<PendingCommand>(outcome).result);
    deadline_ = std::chrono::steady_clock::now() + shared_->options.command_timeout;
    await_command();
  }

  // RFC 9112, 3.2: exactly one Host (400 otherwise); and it must name this server (421).
  std::optional<Reply> check_host(const http::request<http::string_body>& req) const {
    if (req.count(http::field::host) != 1)
      return error_reply(400, "bad_host", req.count(http::field::host) == 0
                                              ? "the request has no Host header (HTTP/1.1 requires one)"
                                              : "the request has more than one Host header");
    const std::string_view host = view(req[http::field::host]);
    if (shared_->host_allowed(host)) return std::nullopt;
    return error_reply(421, "wrong_host",
                       "Host \"" + std::string(host) + "\" is not this server; expected one of " + host_list() +
                           " (more names: ServerOptions::allowed_hosts, aura-host --http-allow-host, aura-site "
                           "--allow-host)");
  }

  std::string host_list() const {
    std::string out;
    for (const auto& h : shared_->hosts) out += (out.empty() ? "" : ", ") + h;
    return out;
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
    res->set(http::field::server, shared_->options.name);
    res->set(http::field::content_type, reply.content_type);
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Content-Security-Policy", "frame-ancestors 'none'");  // no page may frame the dashboard
    res->set("X-Frame-Options", "DENY");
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

  void start_stream(const Request& request) {
    if (!shared_->service.read_authorized(request)) return send(unauthorized_reply(request.authorization), version_, false);
    {
      std::lock_guard lock(shared_->mutex);
      const auto& o = shared_->options;
      Client& client = shared_->clients[client_];
      if (shared_->streams >= o.max_streams || client.streams >= o.max_streams_per_client) {
        return send(error_reply(503, "too_many_streams",
                                "there are " + std::to_string(shared_->streams) + " event streams open (at most " +
                                    std::to_string(o.max_streams) + ", " + std::to_string(o.max_streams_per_client) +
                                    " per client); close one or try again later"),
                    version_, false);
      }
      ++shared_->streams;
      ++client.streams;
      streaming_ = true;
    }
    std::string head = "HTTP/1.1 200 OK\r\nServer: " + shared_->options.name + "\r\nContent-Type: text/event-stream\r\n"
                       "Cache-Control: no-cache\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\n"
                       "Content-Security-Policy: frame-ancestors 'none'\r\nX-Frame-Options: DENY\r\n\r\n"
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
      update = shared_->service.stream_update();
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
  std::string client_;      // the source address
  bool overflow_ = false;   // accepted over a limit: one request, an authenticated POST
  bool streaming_ = false;  // counted as an event stream
};

}  // namespace

std::pair<std::string, std::uint16_t> parse_listen_address(const std::string& spec, std::string_view flag) {
  const std::string named = std::string(flag) + " " + spec;
  std::string host = "127.0.0.1";
  std::string port_text = spec;
  if (!spec.empty() && spec.front() == '[') {
    const auto close = spec.find(']');
    if (close == std::string::npos || close + 1 >= spec.size() || spec[close + 1] != ':')
      throw std::invalid_argument(named + ": expected [IPv6]:PORT");
    host = spec.substr(1, close - 1);
    port_text = spec.substr(close + 2);
  } else if (const auto colon = spec.rfind(':'); colon != std::string::npos) {
    if (colon > 0) host = spec.substr(0, colon);
    port_text = spec.substr(colon + 1);
  }
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (port_text.empty() || ec != std::errc() || end != port_text.data() + port_text.size() || port > 65535)
    throw std::invalid_argument(named + ": found port \"" + port_text +
                                "\", expected HOST:PORT, :PORT or PORT with PORT in 0..65535");
  boost::system::error_code bad;
  net::ip::make_address(host, bad);
  if (bad) throw std::invalid_argument(named + ": \"" + host + "\" is not an IP address (e.g. 127.0.0.1, ::1, 0.0.0.0)");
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

AcceptBackoff::Step AcceptBackoff::failed() {
  next_ = failures_ == 0 ? first_ : std::min(max_, next_ * 2);
  return {next_, failures_++ == 0};
}

std::uint64_t AcceptBackoff::succeeded() { return std::exchange(failures_, 0); }

struct Server::Impl {
  std::shared_ptr<Shared> shared;
  net::io_context ioc;
  tcp::acceptor acceptor{ioc};
  net::steady_timer retry{ioc};  // the next accept after a failed one
  AcceptBackoff backoff;
  std::vector<std::thread> threads;

  Impl(Service service, ServerOptions options)
      : shared(std::make_shared<Shared>(std::move(service), std::move(options))),
        backoff(shared->options.accept_backoff_first, shared->options.accept_backoff_max) {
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
    set_hosts(address);
    accept();
    for (unsigned i = 0; i < std::max(1u, o.threads); ++i) threads.emplace_back([this] { ioc.run(); });
  }

  ~Impl() {
    ioc.stop();
    for (auto& t : threads) t.join();
  }

  // The Host values this server answers to (Shared::host_allowed).
  void set_hosts(const net::ip::address& bound) {
    const std::string port = std::to_string(acceptor.local_endpoint().port());
    shared->port_suffix = ":" + port;
    shared->any_ip_host = bound.is_unspecified();
    std::vector<std::string> names = {"localhost", "127.0.0.1", "[::1]",
                                      bound.is_v6() ? "[" + bound.to_string() + "]" : bound.to_string()};
    for (const auto& name : shared->options.allowed_hosts) names.push_back(lowercase(name));
    for (const auto& name : names) {
      shared->hosts.push_back(name + shared->port_suffix);
      if (port == "80") shared->hosts.push_back(name);
    }
  }

  void accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (ec) {  // e.g. EMFILE: retrying at once would spin and log without end
        const auto step = backoff.failed();
        if (step.log)
          spdlog::warn("api: accept failed: {}; retrying after {} ms, then less often (up to {} ms); logged once until "
                       "it succeeds again",
                       ec.message(), step.delay.count(), shared->options.accept_backoff_max.count());
        retry.expires_after(step.delay);
        retry.async_wait([this](beast::error_code wait_ec) {
          if (!wait_ec) accept();
        });
        return;
      }
      if (const auto failures = backoff.succeeded())
        spdlog::info("api: accepting connections again after {} failed accepts", failures);
      std::make_shared<Session>(std::move(socket), shared)->start();
      accept();
    });
  }
};

Service api_service(Api& api) {
  return {[&api](const Request& r) { return api.handle(r); },
          [&api](std::string_view authorization) { return api.authorized(authorization); },
          [&api] { return api.stream_update(); }, [&api](const Request& r) { return api.read_authorized(r); }};
}

namespace {

Service checked(Service service) {
  if (!service.handle) throw std::invalid_argument("api::Server: the service has no handle");
  if (static_cast<bool>(service.stream_update) != static_cast<bool>(service.read_authorized))
    throw std::invalid_argument("api::Server: a service's stream_update and read_authorized go together");
  return service;
}

}  // namespace

Server::Server(Service service, ServerOptions options)
    : impl_(std::make_unique<Impl>(checked(std::move(service)), std::move(options))) {}

Server::~Server() = default;

std::uint16_t Server::port() const { return impl_->acceptor.local_endpoint().port(); }

std::string Server::url() const {
  const auto endpoint = impl_->acceptor.local_endpoint();
  const std::string host = endpoint.address().is_v6() ? "[" + endpoint.address().to_string() + "]" : endpoint.address().to_string();
  return "http://" + host + ":" + std::to_string(endpoint.port()) + "/";
}

}  // namespace aura::api
