// The REST API over real sockets, on a real run: tasks/hand_layup on a generated live
// pattern (perception off, bt-only engine, the prog executor's simulated UR5), with the
// server on an ephemeral loopback port and a Boost.Beast client. Covers every endpoint's
// shape, auth failures, malformed bodies, unknown ids, oversized requests, a manual skill
// trigger that reaches the robot, a stop that halts it, the SSE stream, and the ended run.
// With the sound plugin built, the profile's sound monitor is switched on, so a typed
// utterance is interpreted like speech.
#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <thread>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "aura/api/server.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/runtime/runtime.hpp"
#include "aura/task/loader.hpp"
#include "live_api_run.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

namespace {

constexpr const char* kToken = "test-token-0123456789abcdef";

// One run with its API for the whole test program (live; ends in the last test case).
using Fixture = aura::test::LiveApiRun;

Fixture& fixture() {
  static aura::api::ServerOptions limits = [] {
    aura::api::ServerOptions o;
    o.max_body_bytes = 4096;
    o.max_header_bytes = 4096;
    return o;
  }();
  static Fixture f(AURA_SOURCE_DIR "/tasks/hand_layup",
                   {"workflow_config.monitors.perception.enabled=false",
#ifdef AURA_SOUND_PLUGIN
                    "workflow_config.monitors.sound.enabled=true",
#endif
                    "workflow_config.decision_engine.mode=bt-only"},
                   "pattern:64x48@20:120", kToken, limits);
  return f;
}

// The Host a client of `port` on loopback sends (the server refuses any other).
std::string host_of(std::uint16_t port) { return "127.0.0.1:" + std::to_string(port); }
std::string host_line() { return "Host: " + host_of(fixture().server->port()) + "\r\n"; }

struct Response {
  unsigned status = 0;
  std::string content_type;
  std::string body;
  http::response<http::string_body> raw;
  json body_json() const { return json::parse(body); }
  std::string code() const { return body_json()["error"]["code"]; }
};

Response request(http::verb method, const std::string& target, const std::string& body = "",
                 const std::string& authorization = "", const std::string& content_type = "application/json") {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), fixture().server->port()));
  http::request<http::string_body> req(method, target, 11);
  req.set(http::field::host, host_of(fixture().server->port()));
  if (!authorization.empty()) req.set(http::field::authorization, authorization);
  if (!body.empty()) {
    req.set(http::field::content_type, content_type);
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  Response out;
  http::read(stream, buffer, out.raw);
  out.status = out.raw.result_int();
  out.content_type = std::string(out.raw[http::field::content_type]);
  out.body = out.raw.body();
  return out;
}

Response get(const std::string& target) { return request(http::verb::get, target, "", std::string("Bearer ") + kToken); }
Response post(const std::string& target, const std::string& body = "", const std::string& token = kToken) {
  return request(http::verb::post, target, body, token.empty() ? "" : "Bearer " + token);
}

// Sends raw bytes and returns everything the server answers until it closes.
std::string raw_exchange(const std::string& bytes) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), fixture().server->port()));
  net::write(socket, net::buffer(bytes));
  std::string out;
  beast::error_code ec;
  char chunk[4096];
  while (true) {
    const std::size_t n = socket.read_some(net::buffer(chunk), ec);
    if (ec) break;
    out.append(chunk, n);
  }
  return out;
}

template <class Pred>
json wait_for(const std::string& target, Pred pred, std::chrono::seconds limit = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  json last;
  while (std::chrono::steady_clock::now() < deadline) {
    last = get(target).body_json();
    if (pred(last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  FAIL("timed out waiting on " << target << "; last answer: " << last.dump());
  return last;
}

}  // namespace

TEST_CASE("read endpoints answer JSON of the documented shape") {
  wait_for("/api/health", [](const json& h) { return h["cycle"].get<int>() > 3; });

  const auto health = get("/api/health");
  CHECK(health.status == 200);
  CHECK(health.content_type == "application/json");
  const json h = health.body_json();
  CHECK(h["ok"] == true);
  CHECK(h["task"] == "hand_layup");
  CHECK(h["running"] == true);
  CHECK(h["source"]["kind"] == "pattern");

  const json state = get("/api/state").body_json();
  CHECK(state["task"] == "hand_layup");
  CHECK(state["objects"].contains("resin_bottle"));
  CHECK(state["steps"].is_object());

  const json dag = get("/api/dag").body_json();
  REQUIRE(dag["nodes"].size() == fixture().task.dag.nodes.size());
  for (const auto& node : dag["nodes"]) {
    CHECK(node["id"].is_string());
    CHECK((node["status"] == "pending" || node["status"] == "in_progress" || node["status"] == "completed"));
  }
  CHECK(dag["counts"]["pending"].get<std::size_t>() + dag["counts"]["in_progress"].get<std::size_t>() +
            dag["counts"]["completed"].get<std::size_t>() ==
        dag["nodes"].size());

  const json skills = get("/api/skills").body_json();
  REQUIRE(skills["skills"].size() == fixture().task.skills.size());
  CHECK(skills["skills"][0]["id"] == fixture().task.skills[0].id);
  CHECK(skills["skills"][0]["run_status"].contains("status"));

  const json monitors = get("/api/monitors").body_json()["monitors"];
  REQUIRE(monitors.contains("perception"));
  CHECK(monitors["perception"]["configured"] == false);
  CHECK(monitors["perception"]["running"] == false);

  const json robot = get("/api/robot").body_json();
  CHECK(robot["busy"] == false);
  CHECK(robot["status"] == "idle");
  CHECK(robot["runs"].is_array());

  const json timeline = get("/api/timeline").body_json();
  CHECK(timeline["predicted"].is_array());
  CHECK(timeline["ground_truth"].is_null());  // a pattern has no annotations
  CHECK(timeline["duration"] == 120.0);

  const auto frame = get("/api/frame.jpg");
  CHECK(frame.status == 200);
  CHECK(frame.content_type == "image/jpeg");
  REQUIRE(frame.body.size() > 2);
  CHECK(static_cast<unsigned char>(frame.body[0]) == 0xFF);
  CHECK(static_cast<unsigned char>(frame.body[1]) == 0xD8);

  const auto page = get("/");
  CHECK(page.status == 200);
  CHECK(page.content_type.rfind("text/html", 0) == 0);
}

TEST_CASE("decisions carry their traces and a cursor") {
  const json all = wait_for("/api/decisions", [](const json& d) { return !d["decisions"].empty(); });
  const json& first = all["decisions"][0];
  CHECK(first["seq"].get<std::uint64_t>() >= 1);
  CHECK(first["decision"].is_string());
  CHECK(first["trace"].is_array());
  const std::uint64_t next = all["next"];
  CHECK(next >= all["decisions"].back()["seq"].get<std::uint64_t>());
  const json newer = get("/api/decisions?since=" + std::to_string(next)).body_json();
  for (const auto& d : newer["decisions"]) CHECK(d["seq"].get<std::uint64_t>() > next);

  CHECK(get("/api/decisions?since=-1").code() == "bad_query");
  CHECK(get("/api/decisions?since=abc").status == 400);
}

TEST_CASE("mutations need the bearer token") {
  const auto none = post("/api/robot/stop", "", "");
  CHECK(none.status == 401);
  CHECK(none.code() == "unauthorized");
  CHECK(std::string(none.raw[http::field::www_authenticate]).rfind("Bearer", 0) == 0);

  const auto wrong = post("/api/robot/stop", "", "not-the-token-at-all-000000");
  CHECK(wrong.status == 401);
  CHECK(wrong.body_json()["error"]["message"] == "the bearer token is wrong");

  const auto basic = request(http::verb::post, "/api/robot/stop", "", std::string("Basic ") + kToken);
  CHECK(basic.status == 401);

  // a prefix of the token is not the token
  CHECK(post("/api/robot/stop", "", std::string(kToken).substr(0, 10)).status == 401);
  // reads need it too (docs/api.md, "Security model")
  const auto anonymous_read = request(http::verb::get, "/api/robot");
  CHECK(anonymous_read.status == 401);
  CHECK(anonymous_read.code() == "unauthorized");
  CHECK(get("/api/robot").status == 200);
}

TEST_CASE("malformed bodies get 400/415 with a reason") {
  auto bad = post("/api/utterance", "{\"text\": ");
  CHECK(bad.status == 400);
  CHECK(bad.code() == "malformed_json");
  CHECK(post("/api/utterance", "[1, 2]").code() == "malformed_body");
  CHECK(post("/api/utterance", "{\"text\": 1e999}").code() == "malformed_json");
  CHECK(post("/api/utterance", "{}").code() == "malformed_body");
  CHECK(post("/api/utterance", "{\"text\": \"\"}").code() == "malformed_body");
  const auto extra = post("/api/utterance", "{\"text\": \"hi\", \"volume\": 3}");
  CHECK(extra.code() == "malformed_body");
  CHECK(extra.body_json()["error"]["message"].get<std::string>().find("volume") != std::string::npos);
  CHECK(post("/api/skills/move_roller_to_workplace/execute", "{\"parameters\": 5}").code() == "malformed_body");
  const auto form = request(http::verb::post, "/api/utterance", "text=hi", std::string("Bearer ") + kToken,
                            "application/x-www-form-urlencoded");
  CHECK(form.status == 415);
  CHECK(form.code() == "unsupported_media_type");

  const std::string garbage = raw_exchange("NOT HTTP AT ALL\r\n\r\n");
  CHECK(garbage.rfind("HTTP/1.1 400", 0) == 0);
  CHECK(garbage.find("\"bad_request\"") != std::string::npos);
}

TEST_CASE("unknown ids, paths and methods") {
  const auto skill = post("/api/skills/no_such_skill/execute");
  CHECK(skill.status == 404);
  CHECK(skill.code() == "unknown_skill");
  const auto monitor = post("/api/monitors/no_such_monitor/disable");
  CHECK(monitor.status == 404);
  CHECK(monitor.code() == "unknown_monitor");
  // a percent-decoded id that is not UTF-8 still gets a JSON answer (found by fuzz_api_request)
  const auto bytes = post("/api/monitors/%FF%FE/enable");
  CHECK(bytes.status == 404);
  CHECK(bytes.code() == "unknown_monitor");
  CHECK(get("/api/nothing").code() == "not_found");
  CHECK(get("/no/such/file.js").status == 404);
  const auto wrong_method = get("/api/robot/stop");
  CHECK(wrong_method.status == 405);
  CHECK(std::string(wrong_method.raw[http::field::allow]) == "POST");
  CHECK(post("/api/state").status == 405);
  CHECK(std::string(post("/api/events").raw[http::field::allow]) == "GET");
  CHECK(get("/api/monitors/perception/enable").status == 405);
  CHECK(post("/api/monitors/perception").code() == "not_found");
  CHECK(post("/api/skills/x/run").code() == "not_found");
  CHECK(request(http::verb::delete_, "/api/state").status == 405);
}

TEST_CASE("oversized requests are refused before they are read") {
  const auto big = post("/api/utterance", "{\"text\": \"" + std::string(8000, 'a') + "\"}");
  CHECK(big.status == 413);
  CHECK(big.code() == "payload_too_large");

  const auto long_text = post("/api/utterance", "{\"text\": \"" + std::string(2500, 'a') + "\"}");
  CHECK(long_text.status == 413);

  const std::string huge_header = raw_exchange("GET /api/health HTTP/1.1\r\n" + host_line() + "X-Big: " +
                                               std::string(6000, 'b') + "\r\n\r\n");
  CHECK(huge_header.rfind("HTTP/1.1 431", 0) == 0);
  CHECK(huge_header.find("\"headers_too_large\"") != std::string::npos);
}

TEST_CASE("a manual trigger reaches the robot and a stop halts it") {
  const auto started = post("/api/skills/move_roller_to_workplace/execute");
  INFO(started.body);
  REQUIRE(started.status == 200);
  CHECK(started.body_json()["ok"] == true);

  const json robot = wait_for("/api/robot", [](const json& r) { return r["busy"] == true; });
  CHECK(robot["skill"] == "move_roller_to_workplace");
  CHECK(robot["status"] == "busy");
  CHECK(robot["program"] == "programs/move_roller_to_workplace.prog");

  const json decisions = get("/api/decisions").body_json();
  bool manual = false;
  for (const auto& d : decisions["decisions"])
    if (d.value("origin", "") == "operator" && d["action"] == "move_roller_to_workplace") manual = !d["trace"].empty();
  CHECK(manual);

  const auto again = post("/api/skills/move_roller_to_workplace/execute");
  CHECK(again.status == 409);
  CHECK(again.code() == "robot_busy");

  const auto stopped = post("/api/robot/stop");
  REQUIRE(stopped.status == 200);
  CHECK(stopped.body_json()["message"] == "stopped 'move_roller_to_workplace'");
  const json idle = wait_for("/api/robot", [](const json& r) { return r["busy"] == false; });
  REQUIRE(!idle["runs"].empty());
  CHECK(idle["runs"].back()["skill"] == "move_roller_to_workplace");
  CHECK(idle["runs"].back()["state"] != "succeeded");

  CHECK(post("/api/robot/stop").body_json()["message"] == "the robot was idle");

  // the executor's refusal comes back with its reason, not "see the log"
  const auto refused = post("/api/skills/move_to_position/execute", R"({"parameters": {"position": "nowhere"}})");
  CHECK(refused.status == 422);
  CHECK(refused.code() == "rejected");
  CHECK(refused.body_json()["error"]["message"].get<std::string>().find("nowhere") != std::string::npos);

  // Recovery: behind the token; the twin has no protective stop, so there is nothing to clear.
  CHECK(post("/api/robot/recover", "", "").status == 401);
  CHECK(post("/api/robot/recover", "{\"force\": true}").code() == "malformed_body");
  const auto recovered = post("/api/robot/recover");
  REQUIRE(recovered.status == 200);
  CHECK(recovered.body_json()["message"] ==
        "prog: nothing to clear: the simulated twin has no protective or emergency stop");
  CHECK(get("/api/robot/recover").status == 405);
}

TEST_CASE("utterances reach the world model; monitors toggle") {
  const auto posted = post("/api/utterance", "{\"text\": \"please bring the roller\"}");
  REQUIRE(posted.status == 200);
  // The world model's events last one cycle, too short to poll for reliably (a sanitizer
  // build misses it); each writer's last evidence persists in monitors.<source>.result, so
  // the events are read there, tagged with their source as the world model tags them.
  const auto events_with = [](const json& s, const std::string& text) {
    std::vector<json> found;
    for (const auto& [source, monitor] : s["monitors"].items()) {
      if (!monitor.contains("result") || !monitor["result"].contains("events")) continue;
      for (json e : monitor["result"]["events"])
        if (e.value("text", "") == text) {
          e["source"] = source;
          found.push_back(std::move(e));
        }
    }
    return found;
  };
  const json state = wait_for("/api/state", [&](const json& s) {
    for (const auto& e : events_with(s, "please bring the roller"))
      if (e.value("type", "") == "utterance") return true;
    return false;
  });
  const std::vector<json> same = events_with(state, "please bring the roller");
  REQUIRE(same.size() == 1);  // once: never a raw copy beside the interpreted one
  CHECK(same[0]["channel"] == "api");
#ifdef AURA_SOUND_PLUGIN
  // Interpreted like speech by the sound monitor: mapped, with confidence 1.
  CHECK(posted.body_json()["message"] == "utterance passed to the monitor 'sound'");
  CHECK(same[0]["source"] == "sound");  // the world model's own: the evidence's source
  CHECK(same[0]["skill"] == "move_roller_to_workplace");
  CHECK(same[0]["item"] == "roller");
  CHECK(same[0]["confidence"] == 1.0);
  CHECK(state["monitors"]["sound"]["result"]["extensions"]["sound"]["last"]["mapping"]["skill"] == "move_roller_to_workplace");
  // A typed context statement moves the object in the world model.
  REQUIRE(post("/api/utterance", "{\"text\": \"The mixing cup is on the storage.\", \"source\": \"dashboard\"}").status == 200);
  const json moved = wait_for("/api/state", [](const json& s) { return s["objects"]["mixing_cup"]["location"] == "storage_area"; });
  CHECK(moved["monitors"]["sound"]["result"]["objects"]["mixing_cup"]["location"] == "storage_area");
  CHECK(moved["monitors"]["sound"]["result"]["events"][0]["type"] == "context_statement");
  CHECK(moved["monitors"]["sound"]["result"]["events"][0]["channel"] == "dashboard");
#else
  CHECK(posted.body_json()["message"] == "utterance queued as a raw event (no monitor takes typed input)");
  CHECK(same[0]["source"] == "events");
  CHECK(!same[0].contains("skill"));
#endif
}

TEST_CASE("the event stream pushes updates as the cycle moves") {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), fixture().server->port()));
  net::write(socket, net::buffer("GET /api/events HTTP/1.1\r\n" + host_line() + "Authorization: Bearer " + kToken + "\r\n\r\n"));
  std::string text;
  std::vector<json> updates;
  char chunk[4096];
  while (updates.size() < 2) {
    const std::size_t n = socket.read_some(net::buffer(chunk));
    text.append(chunk, n);
    std::size_t at;
    while ((at = text.find("\n\n")) != std::string::npos) {
      const std::string event = text.substr(0, at);
      text.erase(0, at + 2);
      const auto data = event.find("data: ");
      if (event.find("event: update") != std::string::npos && data != std::string::npos)
        updates.push_back(json::parse(event.substr(data + 6)));
    }
  }
  CHECK(updates[1]["cycle"].get<std::uint64_t>() > updates[0]["cycle"].get<std::uint64_t>());
  CHECK(updates[0]["robot"].contains("busy"));
  CHECK(updates[0]["steps"].is_object());
  CHECK(updates[0]["running"] == true);
}

TEST_CASE("keep-alive: several requests on one connection") {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), fixture().server->port()));
  beast::flat_buffer buffer;
  for (int i = 0; i < 3; ++i) {
    http::request<http::empty_body> req(http::verb::get, "/api/health", 11);
    req.set(http::field::host, host_of(fixture().server->port()));
    req.set(http::field::authorization, std::string("Bearer ") + kToken);
    http::write(stream, req);
    http::response<http::string_body> res;
    http::read(stream, buffer, res);
    CHECK(res.result_int() == 200);
    CHECK(res.keep_alive());
  }
}

TEST_CASE("a cycle that does not take a command gets 504, a stop still answers; too many connections get 503") {
  // A second API over the same run's world and task, but with a RuntimeControl no cycle
  // ever takes: the command times out instead of hanging the request.
  aura::runtime::RuntimeControl stalled;
  aura::api::Api api({stalled, fixture().runtime->world(), fixture().task, {}}, kToken);
  aura::api::ServerOptions options;
  options.port = 0;
  options.command_timeout = std::chrono::milliseconds(200);
  options.max_connections = 1;
  aura::api::Server server(api, options);

  net::io_context ioc;
  beast::tcp_stream first(ioc);
  first.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port()));
  http::request<http::empty_body> req(http::verb::post, "/api/skills/move_roller_to_workplace/execute", 11);
  req.set(http::field::host, host_of(server.port()));
  req.set(http::field::authorization, std::string("Bearer ") + kToken);
  http::write(first, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  const auto start = std::chrono::steady_clock::now();
  http::read(first, buffer, res);
  CHECK(res.result_int() == 504);
  CHECK(json::parse(res.body())["error"]["code"] == "timeout");
  CHECK(std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(200));
  CHECK(stalled.take().size() == 1);  // the command is still queued

  // A stop is never queued: it reaches the stop path (the executor) from the server's
  // thread and answers while the cycle is stuck.
  int stops = 0;
  stalled.set_stop_handler([&](const std::string& origin, const std::string&) {
    ++stops;
    return aura::runtime::CommandResult{true, "ok", "stopped 'wave' (" + origin + ")"};
  });
  http::request<http::empty_body> stop(http::verb::post, "/api/robot/stop", 11);
  stop.set(http::field::host, host_of(server.port()));
  stop.set(http::field::authorization, std::string("Bearer ") + kToken);
  http::write(first, stop);
  http::response<http::string_body> stopped;
  const auto stop_start = std::chrono::steady_clock::now();
  http::read(first, buffer, stopped);
  CHECK(stopped.result_int() == 200);
  CHECK(json::parse(stopped.body())["message"] == "stopped 'wave' (operator)");
  CHECK(std::chrono::steady_clock::now() - stop_start < std::chrono::milliseconds(200));
  CHECK(stops == 1);
  CHECK(stalled.take().empty());

  // `first` is still open (keep-alive): a second connection is one too many.
  tcp::socket second(ioc);
  second.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port()));
  net::write(second, net::buffer("GET /api/health HTTP/1.1\r\nHost: " + host_of(server.port()) + "\r\n\r\n"));
  std::string answer;
  beast::error_code ec;
  char chunk[4096];
  for (std::size_t n; (n = second.read_some(net::buffer(chunk), ec)) > 0 && !ec;) answer.append(chunk, n);
  CHECK(answer.rfind("HTTP/1.1 503", 0) == 0);
  CHECK(answer.find("\"too_many_connections\"") != std::string::npos);
}

TEST_CASE("the robot's speech: the last 32 lines listed, each one's WAV served, older ones 404") {
  aura::runtime::RuntimeControl speaking;
  for (int i = 1; i <= 33; ++i)
    speaking.publish_speech({0, "line " + std::to_string(i), i % 2 ? "question" : "speech", i * 1.5, 1.0,
                             std::make_shared<const std::string>("RIFF" + std::to_string(i))});
  aura::api::Api api({speaking, fixture().runtime->world(), fixture().task, {}}, kToken);
  const std::string bearer = std::string("Bearer ") + kToken;
  auto get = [&](const char* target, const std::string& authorization) {
    auto answer = api.handle({"GET", target, authorization, "", "", "", ""});
    return std::get<aura::api::Reply>(std::move(answer));
  };
  const auto listed = get("/api/speech", bearer);
  REQUIRE(listed.status == 200);
  const json body = json::parse(listed.body);
  CHECK(body["total"] == 33);
  REQUIRE(body["speech"].size() == 32);
  CHECK(body["speech"][0] == json{{"id", 2}, {"text", "line 2"}, {"kind", "speech"}, {"t", 3.0}, {"duration_s", 1.0},
                                  {"url", "/api/speech/2.wav"}});
  CHECK(body["speech"][31]["id"] == 33);
  const auto clip = get("/api/speech/33.wav", bearer);
  CHECK(clip.status == 200);
  CHECK(clip.content_type == "audio/wav");
  CHECK(clip.body == "RIFF33");
  CHECK(get("/api/speech/1.wav", bearer).status == 404);  // no longer kept
  CHECK(get("/api/speech/34.wav", bearer).status == 404);
  CHECK(get("/api/speech/x.wav", bearer).status == 404);
  CHECK(get("/api/speech/33.mp3", bearer).status == 404);
  CHECK(get("/api/speech", "").status == 401);
  CHECK(get("/api/speech/33.wav", "").status == 401);
}

TEST_CASE("after the run: reads still answer, mutations get 409") {
  fixture().end_run();
  CHECK(fixture().result.stopped_by == "signal");
  const json h = get("/api/health").body_json();
  CHECK(h["running"] == false);
  CHECK(h["stopped_by"] == "signal");
  const auto late = post("/api/robot/stop");
  CHECK(late.status == 409);
  CHECK(late.code() == "run_ended");

  // ground truth the source made itself (the twin's) shows on the timeline once the run ended
  fixture().api->mark_ended("signal", "",
                            json{{"duration", 120.0},
                                 {"interventions", {{{"skill", "move_roller_to_workplace"}, {"start", 10.0}, {"end", 20.0}}}}});
  const json timeline = get("/api/timeline").body_json();
  REQUIRE(timeline["ground_truth"].is_object());
  CHECK(timeline["ground_truth"]["interventions"][0]["skill"] == "move_roller_to_workplace");
  CHECK(timeline["ground_truth"]["duration"] == 120.0);
  fixture().api->mark_ended("signal", "", json{{"duration", "long"}});
  CHECK(get("/api/timeline").body_json()["ground_truth_error"].get<std::string>().find("duration") != std::string::npos);
}

TEST_CASE("listen addresses") {
  using aura::api::parse_listen_address;
  CHECK(parse_listen_address("8080") == std::pair<std::string, std::uint16_t>{"127.0.0.1", 8080});
  CHECK(parse_listen_address(":9000") == std::pair<std::string, std::uint16_t>{"127.0.0.1", 9000});
  CHECK(parse_listen_address("0.0.0.0:80") == std::pair<std::string, std::uint16_t>{"0.0.0.0", 80});
  CHECK(parse_listen_address("[::1]:8080") == std::pair<std::string, std::uint16_t>{"::1", 8080});
  CHECK_THROWS_WITH(parse_listen_address("127.0.0.1:http"), Catch::Contains("expected HOST:PORT"));
  CHECK_THROWS_WITH(parse_listen_address("127.0.0.1:70000"), Catch::Contains("0..65535"));
  CHECK_THROWS_WITH(parse_listen_address("example.org:80"), Catch::Contains("not an IP address"));
  CHECK(aura::api::generate_token().size() == 32);
  CHECK(aura::api::generate_token() != aura::api::generate_token());
}
