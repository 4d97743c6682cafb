// The REST API's hardening over real sockets (docs/api.md, "Security model"): the Host
// check (DNS rebinding), reads behind the token or the read-session cookie, the framing
// headers, case-insensitive media types and Bearer scheme, connection and stream limits
// with an authenticated stop that still gets through a full server, and the acceptor's
// back-off when descriptors run out. The Api serves the hand-layup task's world with a
// RuntimeControl no cycle takes (a stop goes to a counting stop handler).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <mutex>

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include "aura/api/api.hpp"
#include "aura/api/server.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr const char* kToken = "limits-token-0123456789abcdef";
const std::string kBearer = std::string("Bearer ") + kToken;

struct Setup {
  aura::task::Task task = aura::task::load_task(AURA_SOURCE_DIR "/tasks/hand_layup");
  aura::world::WorldModel world{aura::world::world_spec_from_task(task)};
  aura::runtime::RuntimeControl control;
  aura::api::Api api{{control, world, task, {}}, kToken};
  int stops = 0;
  Setup() {
    world.commit_cycle(1, 0.0);
    control.set_stop_handler([this](const std::string& origin, const std::string&) {
      ++stops;
      return aura::runtime::CommandResult{true, "ok", "stopped 'wave' (" + origin + ")"};
    });
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

aura::api::ServerOptions options() {
  aura::api::ServerOptions o;
  o.port = 0;
  o.command_timeout = 200ms;
  return o;
}

// Connects from `from` (any 127.x address is this host's loopback).
tcp::socket connect(net::io_context& ioc, std::uint16_t port, const char* from = "127.0.0.1") {
  tcp::socket socket(ioc);
  socket.open(tcp::v4());
  socket.bind(tcp::endpoint(net::ip::make_address(from), 0));
  socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  return socket;
}

// Writes `bytes` and reads the answer until the server closes or a whole response is in.
std::string talk(tcp::socket& socket, const std::string& bytes) {
  net::write(socket, net::buffer(bytes));
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  beast::error_code ec;
  http::read(socket, buffer, parser, ec);
  if (ec) return "";
  std::ostringstream out;
  out << parser.get();
  return out.str();
}

std::string talk(std::uint16_t port, const std::string& bytes, const char* from = "127.0.0.1") {
  net::io_context ioc;
  auto socket = connect(ioc, port, from);
  return talk(socket, bytes);
}

std::string host(std::uint16_t port) { return "Host: 127.0.0.1:" + std::to_string(port) + "\r\n"; }

std::string get(std::uint16_t port, const std::string& target, const std::string& headers = "") {
  return "GET " + target + " HTTP/1.1\r\n" + host(port) + headers + "\r\n";
}

std::string post(std::uint16_t port, const std::string& target, const std::string& headers = "",
                 const std::string& body = "") {
  return "POST " + target + " HTTP/1.1\r\n" + host(port) + headers + "Content-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

// "HTTP/1.x NNN ..." (an HTTP/1.0 request is answered in HTTP/1.0)
bool status_is(const std::string& answer, int status) {
  return answer.rfind("HTTP/1.", 0) == 0 && answer.substr(9, 3) == std::to_string(status);
}

}  // namespace

TEST_CASE("the Host header must name this server (DNS rebinding)") {
  aura::api::ServerOptions o = options();
  o.allowed_hosts = {"Cell.Local"};
  aura::api::Server server(setup().api, o);
  const std::uint16_t port = server.port();
  const std::string p = std::to_string(port);
  const auto with_host = [&](const std::string& value) {
    return talk(port, "GET /api/health HTTP/1.1\r\nHost: " + value + "\r\n\r\n");
  };
  CHECK(status_is(with_host("127.0.0.1:" + p), 200));
  CHECK(status_is(with_host("localhost:" + p), 200));
  CHECK(status_is(with_host("LocalHost:" + p), 200));
  CHECK(status_is(with_host("[::1]:" + p), 200));
  CHECK(status_is(with_host("cell.local:" + p), 200));  // configured, any case

  const std::string rebound = with_host("attacker.example:" + p);
  CHECK(status_is(rebound, 421));
  CHECK(rebound.find("\"wrong_host\"") != std::string::npos);
  CHECK(rebound.find("attacker.example") != std::string::npos);
  CHECK(status_is(with_host("localhost"), 421));              // the port is part of it
  CHECK(status_is(with_host("localhost:1" + p), 421));
  CHECK(status_is(with_host("10.0.0.1:" + p), 421));          // another address (bound to loopback)
  // a rebound name cannot read the state even with the token the page does not have anyway
  CHECK(status_is(talk(port, "GET /api/state HTTP/1.1\r\nHost: evil:" + p + "\r\nAuthorization: " + kBearer +
                                     "\r\n\r\n"),
                  421));

  const std::string missing = talk(port, "GET /api/health HTTP/1.1\r\n\r\n");
  CHECK(status_is(missing, 400));
  CHECK(missing.find("no Host header") != std::string::npos);
  CHECK(status_is(talk(port, "GET /api/health HTTP/1.0\r\n\r\n"), 400));
  CHECK(status_is(talk(port, "GET /api/health HTTP/1.1\r\n" + host(port) + host(port) + "\r\n"), 400));
}

TEST_CASE("bound to every address, any IP literal with the port passes, names do not") {
  aura::api::ServerOptions o = options();
  o.address = "0.0.0.0";
  aura::api::Server server(setup().api, o);
  const std::string p = std::to_string(server.port());
  CHECK(status_is(talk(server.port(), "GET /api/health HTTP/1.1\r\nHost: 192.168.1.20:" + p + "\r\n\r\n"), 200));
  CHECK(status_is(talk(server.port(), "GET /api/health HTTP/1.1\r\nHost: robot.example:" + p + "\r\n\r\n"), 421));
}

TEST_CASE("reads need the token or the read-session cookie; the cookie never mutates") {
  aura::api::Server server(setup().api, options());
  const std::uint16_t port = server.port();
  CHECK(status_is(talk(port, get(port, "/api/health")), 200));  // the liveness probe is open
  CHECK(status_is(talk(port, get(port, "/")), 200));            // and the dashboard's files
  for (const char* target : {"/api/state", "/api/frame.jpg", "/api/robot", "/api/decisions", "/api/events"}) {
    INFO(target);
    const std::string anonymous = talk(port, get(port, target));
    CHECK(status_is(anonymous, 401));
    CHECK(anonymous.find("WWW-Authenticate: Bearer") != std::string::npos);
  }
  CHECK(status_is(talk(port, get(port, "/api/state", "Authorization: " + kBearer + "\r\n")), 200));

  const std::string session = talk(port, post(port, "/api/session", "Authorization: " + kBearer + "\r\n"));
  REQUIRE(status_is(session, 200));
  const auto at = session.find("Set-Cookie: aura_read=");
  REQUIRE(at != std::string::npos);
  const std::string cookie_line = session.substr(at, session.find("\r\n", at) - at);
  CHECK(cookie_line.find("HttpOnly") != std::string::npos);
  CHECK(cookie_line.find("SameSite=Strict") != std::string::npos);
  const std::string cookie = cookie_line.substr(12, cookie_line.find(';') - 12);  // aura_read=...
  CHECK(cookie.find(kToken) == std::string::npos);                                  // not the token itself
  CHECK(status_is(talk(port, get(port, "/api/state", "Cookie: other=1; " + cookie + "\r\n")), 200));
  CHECK(status_is(talk(port, get(port, "/api/state", "Cookie: aura_read=guess\r\n")), 401));
  CHECK(status_is(talk(port, post(port, "/api/robot/stop", "Cookie: " + cookie + "\r\n")), 401));
  CHECK(status_is(talk(port, post(port, "/api/session")), 401));
}

TEST_CASE("every answer forbids framing") {
  aura::api::Server server(setup().api, options());
  for (const char* target : {"/", "/app.js", "/api/health", "/api/nothing"}) {
    INFO(target);
    const std::string answer = talk(server.port(), get(server.port(), target, "Authorization: " + kBearer + "\r\n"));
    CHECK(answer.find("Content-Security-Policy: frame-ancestors 'none'\r\n") != std::string::npos);
    CHECK(answer.find("X-Frame-Options: DENY\r\n") != std::string::npos);
  }
}

TEST_CASE("media types and the Bearer scheme are case-insensitive") {
  aura::api::Server server(setup().api, options());
  const std::uint16_t port = server.port();
  const auto session = [&](const std::string& headers, const std::string& body = "") {
    return talk(port, post(port, "/api/session", headers, body));
  };
  CHECK(status_is(session("Authorization: bearer " + std::string(kToken) + "\r\n"), 200));
  CHECK(status_is(session("Authorization: BEARER  " + std::string(kToken) + "\r\n"), 200));
  CHECK(status_is(session("Authorization: Bearer" + std::string(kToken) + "\r\n"), 401));  // no space: no scheme
  CHECK(status_is(session("Authorization: " + kBearer + "\r\nContent-Type: Application/JSON; charset=utf-8\r\n", "{}"),
                  200));
  CHECK(status_is(session("Authorization: " + kBearer + "\r\nContent-Type: text/json\r\n", "{}"), 415));
}

TEST_CASE("a manual trigger refuses parameters the skill does not take") {
  aura::api::Server server(setup().api, options());
  const std::uint16_t port = server.port();
  const auto execute = [&](const std::string& skill, const std::string& body) {
    return talk(port, post(port, "/api/skills/" + skill + "/execute",
                           "Authorization: " + kBearer + "\r\nContent-Type: application/json\r\n", body));
  };
  const std::string unknown = execute("wait", R"({"parameters": {"seconds": 1, "volume": 3}})");
  CHECK(status_is(unknown, 400));
  CHECK(unknown.find("unknown parameter \\\"volume\\\" for skill 'wait'; it takes seconds (number)") != std::string::npos);
  CHECK(execute("clean_table", R"({"parameters": {"seconds": 1}})").find("it takes none") != std::string::npos);
  // a declared one passes the API's checks and is queued (no cycle takes it here: 504)
  CHECK(status_is(execute("wait", R"({"parameters": {"seconds": 1}})"), 504));
}

TEST_CASE("a server filled by one client still takes an authenticated stop") {
  aura::api::ServerOptions o = options();
  o.max_connections = 8;
  o.max_connections_per_client = 8;
  o.max_streams = 2;
  o.max_streams_per_client = 2;
  o.overflow_slots = 4;
  o.overflow_timeout = 1000ms;
  aura::api::Server server(setup().api, o);
  const std::uint16_t port = server.port();
  net::io_context ioc;
  std::vector<tcp::socket> held;

  // two event streams (the most there may be), then a third is refused
  for (int i = 0; i < 2; ++i) {
    held.push_back(connect(ioc, port));
    net::write(held.back(), net::buffer(get(port, "/api/events", "Authorization: " + kBearer + "\r\n")));
    char head[12];
    net::read(held.back(), net::buffer(head));
    CHECK(std::string(head, 12) == "HTTP/1.1 200");
  }
  const std::string third = talk(port, get(port, "/api/events", "Authorization: " + kBearer + "\r\n"));
  CHECK(status_is(third, 503));
  CHECK(third.find("\"too_many_streams\"") != std::string::npos);

  // idle and slowloris connections past the limit and past every overflow slot
  for (int i = 0; i < 20; ++i) {
    held.push_back(connect(ioc, port));
    if (i % 2) net::write(held.back(), net::buffer(std::string("GET /api/health HTTP/1.1\r\nHo")));
  }
  std::this_thread::sleep_for(100ms);  // let the server accept them all
  const std::string anonymous = talk(port, get(port, "/api/health"));
  CHECK(status_is(anonymous, 503));
  CHECK(anonymous.find("\"too_many_connections\"") != std::string::npos);
  CHECK(status_is(talk(port, post(port, "/api/robot/stop", "Authorization: Bearer wrong-token-000000\r\n")), 503));

  const int before = setup().stops;
  const auto start = std::chrono::steady_clock::now();
  const std::string stop = talk(port, post(port, "/api/robot/stop", "Authorization: " + kBearer + "\r\n"));
  CHECK(status_is(stop, 200));
  CHECK(stop.find("stopped 'wave' (operator)") != std::string::npos);
  CHECK(setup().stops == before + 1);
  CHECK(std::chrono::steady_clock::now() - start < 900ms);  // served, not left to the 1 s overflow deadline

  held.clear();  // the client goes away: the server serves everyone again
  std::this_thread::sleep_for(200ms);
  CHECK(status_is(talk(port, get(port, "/api/health")), 200));
}

TEST_CASE("one client address cannot take the connections of another") {
  aura::api::ServerOptions o = options();
  o.max_connections_per_client = 3;
  aura::api::Server server(setup().api, o);
  const std::uint16_t port = server.port();
  net::io_context ioc;
  std::vector<tcp::socket> held;
  for (int i = 0; i < 3; ++i) held.push_back(connect(ioc, port, "127.0.0.1"));
  std::this_thread::sleep_for(100ms);
  CHECK(status_is(talk(port, get(port, "/api/health"), "127.0.0.1"), 503));
  CHECK(status_is(talk(port, get(port, "/api/health"), "127.0.0.2"), 200));
}

TEST_CASE("accept failures back off, doubling, and log once per episode") {
  aura::api::AcceptBackoff backoff(50ms, 1000ms);
  std::vector<long> delays;
  std::vector<bool> logs;
  for (int i = 0; i < 7; ++i) {
    const auto step = backoff.failed();
    delays.push_back(static_cast<long>(step.delay.count()));
    logs.push_back(step.log);
  }
  CHECK(delays == std::vector<long>{50, 100, 200, 400, 800, 1000, 1000});
  CHECK(logs == std::vector<bool>{true, false, false, false, false, false, false});
  CHECK(backoff.succeeded() == 7);
  CHECK(backoff.succeeded() == 0);
  const auto again = backoff.failed();
  CHECK(again.delay == 50ms);
  CHECK(again.log);
}

namespace {

// Lowers RLIMIT_NOFILE to what is open and takes every free descriptor below it; restores both.
struct NoFreeDescriptors {
  rlimit saved{};
  int base = ::open("/dev/null", O_RDONLY);
  std::vector<int> taken;
  NoFreeDescriptors() {
    REQUIRE(base >= 0);
    getrlimit(RLIMIT_NOFILE, &saved);
    int highest = 0;
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
      highest = std::max(highest, std::stoi(entry.path().filename().string()));
    rlimit lowered = saved;
    lowered.rlim_cur = static_cast<rlim_t>(highest + 1);
    setrlimit(RLIMIT_NOFILE, &lowered);
    for (int fd; (fd = dup(base)) >= 0;) taken.push_back(fd);
  }
  ~NoFreeDescriptors() {
    for (int fd : taken) close(fd);
    close(base);
    setrlimit(RLIMIT_NOFILE, &saved);
  }
};

// Every message logged, in memory. A class of the test's own: UBSan's vptr check refuses a
// call on spdlog's ringbuffer_sink, whose type_info the spdlog library holds too.
class MemorySink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override { lines_.emplace_back(msg.payload.data(), msg.payload.size()); }
  void flush_() override {}

 private:
  std::vector<std::string> lines_;
};

}  // namespace

TEST_CASE("out of descriptors: the acceptor backs off, logs once, and recovers") {
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
  // UBSan's vptr check probes memory through a pipe, which cannot be opened with no
  // descriptor free, and then reports every virtual call as "invalid vptr". This case
  // runs in the plain build (the README's test command) only.
  WARN("skipped under the sanitizers: they need file descriptors of their own");
  return;
#endif
#endif
  auto sink = std::make_shared<MemorySink>();
  auto previous = spdlog::default_logger();
  auto logger = std::make_shared<spdlog::logger>("limits", sink);
  logger->set_level(spdlog::level::info);
  spdlog::set_default_logger(logger);
  aura::api::ServerOptions o = options();
  o.accept_backoff_first = 10ms;
  o.accept_backoff_max = 40ms;
  aura::api::Server server(setup().api, o);
  net::io_context ioc;
  tcp::socket client(ioc);
  client.open(tcp::v4());  // its descriptor before there are none
  const auto lines_with = [&](std::string_view text) {
    int n = 0;
    for (const auto& line : sink->lines()) n += line.find(text) != std::string::npos;
    return n;
  };
  {
    NoFreeDescriptors exhausted;
    client.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port()));
    for (int i = 0; i < 500 && lines_with("accept failed") == 0; ++i) std::this_thread::sleep_for(10ms);
    std::this_thread::sleep_for(300ms);  // some more failed accepts, 10 ms doubling to 40 ms apart
  }
  const std::string answer = talk(client, get(server.port(), "/api/health"));
  spdlog::set_default_logger(previous);
  CHECK(status_is(answer, 200));
  CHECK(lines_with("accept failed") == 1);
  CHECK(lines_with("accepting connections again after") == 1);
}
