// A JSON-over-HTTP service for tests: a real HTTP/1.1 server (Boost.Beast) on 127.0.0.1 and
// an ephemeral port, serving one connection at a time, one request per connection (it
// closes after answering, so a client's reuse of the connection is tested too).
//
// Every request body goes to the handler on the server's thread; its Answer (status, body,
// a delay before writing) goes back as application/json. A handler that throws answers
// 400 {"error": what}. The destructor unblocks accept and joins the thread. The pose and
// segmentation test services are handlers over this.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

namespace aura::test {

class JsonPostServer {
 public:
  struct Answer {
    int status = 200;
    std::string body;
    std::chrono::milliseconds delay{0};
  };
  using Handler = std::function<Answer(const std::string& body)>;

  explicit JsonPostServer(Handler handler) : handler_(std::move(handler)), acceptor_(io_) {
    namespace ip = boost::asio::ip;
    const ip::tcp::endpoint endpoint(ip::make_address("127.0.0.1"), 0);
    acceptor_.open(endpoint.protocol());
    acceptor_.bind(endpoint);
    acceptor_.listen();
    port_ = acceptor_.local_endpoint().port();
    thread_ = std::thread([this] { serve(); });
  }
  ~JsonPostServer() {
    stopping_ = true;
    boost::system::error_code ec;
    boost::asio::ip::tcp::socket poke(io_);
    poke.connect({boost::asio::ip::make_address("127.0.0.1"), port_}, ec);  // unblocks accept
    thread_.join();
  }
  JsonPostServer(const JsonPostServer&) = delete;
  JsonPostServer& operator=(const JsonPostServer&) = delete;

  std::string url(const std::string& path) const { return "http://127.0.0.1:" + std::to_string(port_) + path; }
  int requests() const { return requests_; }

 private:
  void serve() {
    namespace http = boost::beast::http;
    while (!stopping_) {
      boost::asio::ip::tcp::socket socket(io_);
      boost::system::error_code ec;
      acceptor_.accept(socket, ec);
      if (ec || stopping_) continue;
      boost::beast::flat_buffer buffer;
      http::request<http::string_body> request;
      http::read(socket, buffer, request, ec);
      if (ec) continue;
      ++requests_;
      Answer answer;
      try {
        answer = handler_(request.body());
      } catch (const std::exception& e) {
        answer = {400, std::string("{\"error\": \"") + e.what() + "\"}", {}};
      }
      std::this_thread::sleep_for(answer.delay);
      http::response<http::string_body> response{static_cast<http::status>(answer.status), request.version()};
      response.set(http::field::content_type, "application/json");
      response.body() = std::move(answer.body);
      response.prepare_payload();
      http::write(socket, response, ec);
      socket.shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
    }
  }

  Handler handler_;
  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  unsigned short port_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int> requests_{0};
  std::thread thread_;
};

}  // namespace aura::test
