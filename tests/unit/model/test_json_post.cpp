// The JSON POST client of the non-chat model services against a local HTTP server
// (tests/support/json_post_server.hpp): the body arrives as sent, any status comes back
// with its body, only transport failures throw, and the poster is reusable after one.
#include <catch2/catch.hpp>

#include <chrono>
#include <string>

#include <boost/asio.hpp>

#include "aura/model/json_post.hpp"
#include "json_post_server.hpp"

using aura::model::JsonPostError;
using aura::model::JsonPoster;
using aura::test::JsonPostServer;

namespace {

// A port nothing listens on: bound, then closed.
unsigned short closed_port() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor acceptor(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return acceptor.local_endpoint().port();
}

}  // namespace

TEST_CASE("a JSON POST sends the body and returns status and body, whatever the status") {
  std::string received;
  JsonPostServer server([&received](const std::string& body) -> JsonPostServer::Answer {
    received = body;
    if (body == R"({"fail": true})") return {503, R"({"error": "warming up"})", {}};
    return {200, R"({"ok": true})", {}};
  });
  JsonPoster poster;
  const auto ok = poster.post(server.url("/segment"), R"({"image": "abc"})", 5.0);
  CHECK(ok.status == 200);
  CHECK(ok.body == R"({"ok": true})");
  CHECK(received == R"({"image": "abc"})");
  const auto busy = poster.post(server.url("/segment"), R"({"fail": true})", 5.0);
  CHECK(busy.status == 503);
  CHECK(busy.body == R"({"error": "warming up"})");
  CHECK(server.requests() == 2);
}

TEST_CASE("only transport failures throw, with curl's reason, and the poster works after one") {
  JsonPoster poster;
  const std::string nowhere = "http://127.0.0.1:" + std::to_string(closed_port()) + "/pose";
  CHECK_THROWS_WITH(poster.post(nowhere, "{}", 2.0), Catch::Contains("onnect"));  // "Couldn't connect to server"

  JsonPostServer slow([](const std::string&) -> JsonPostServer::Answer {
    return {200, "{}", std::chrono::milliseconds(800)};
  });
  // It would answer 200 after 0.8 s: the throw is the 0.2 s timeout.
  CHECK_THROWS_AS(poster.post(slow.url("/pose"), "{}", 0.2), JsonPostError);

  JsonPostServer fine([](const std::string&) -> JsonPostServer::Answer { return {200, "[]", {}}; });
  CHECK(poster.post(fine.url("/pose"), "{}", 5.0).body == "[]");
}
