// Manual skill triggers over real sockets on a real live run (tasks/hand_layup on a
// generated pattern, perception off, bt-only engine, the prog executor's simulated UR5):
// the decision engine's gates refuse a trigger with the reason in the answer (preconditions,
// trigger steps, no repetition), "force" needs a reason and is recorded in the decision,
// unknown parameters are refused, and a wait beyond the program language's bound is refused.
#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "live_api_run.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

namespace {

constexpr const char* kToken = "trigger-token-0123456789abcdef";

aura::test::LiveApiRun& fixture() {
  static aura::test::LiveApiRun f(AURA_SOURCE_DIR "/tasks/hand_layup",
                                  {"workflow_config.monitors.perception.enabled=false",
                                   "workflow_config.monitors.sound.enabled=false",
                                   "workflow_config.decision_engine.mode=bt-only"},
                                  "pattern:64x48@20:300", kToken);
  return f;
}

using Response = aura::test::ApiAnswer;

Response request(http::verb method, const std::string& target, const std::string& body = "") {
  return aura::test::api_request(fixture().server->port(), method, target, body, kToken);
}

Response execute(const std::string& skill, const std::string& body = "") {
  return request(http::verb::post, "/api/skills/" + skill + "/execute", body);
}
json get(const std::string& target) { return request(http::verb::get, target).body_json(); }

template <class Pred>
json wait_for(const std::string& target, Pred pred, std::chrono::seconds limit = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  json last;
  while (std::chrono::steady_clock::now() < deadline) {
    last = get(target);
    if (pred(last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  FAIL("timed out waiting on " << target << "; last answer: " << last.dump());
  return last;
}

// The operator's decision row for `skill` (the status is published at the end of the cycle
// that carried the command out, so it is waited for).
json operator_row(const std::string& skill) {
  const json decisions = wait_for("/api/decisions", [&](const json& all) {
    for (const auto& d : all["decisions"])
      if (d.value("origin", "") == "operator" && d["action"] == skill) return true;
    return false;
  });
  json row;
  for (const auto& d : decisions["decisions"])
    if (d.value("origin", "") == "operator" && d["action"] == skill) row = d;
  return row;
}

void stop_and_wait_idle() {
  REQUIRE(request(http::verb::post, "/api/robot/stop").status == 200);
  wait_for("/api/robot", [](const json& r) { return r["busy"] == false; });
}

}  // namespace

TEST_CASE("a trigger the engine's gates refuse is answered 409 with the reason") {
  wait_for("/api/health", [](const json& h) { return h["cycle"].get<int>() > 3; });
  // preconditions: the roller is in storage, not at the workplace
  const auto roller = execute("return_roller_to_storage");
  INFO(roller.body);
  CHECK(roller.status == 409);
  CHECK(roller.code() == "refused");
  CHECK_THAT(roller.message(), Catch::Contains("'return_roller_to_storage' refused by the decision engine's gates: "
                                               "preconditions: roller.location == storage_area"));
  CHECK_THAT(roller.message(), Catch::Contains("\"force\": true with a \"reason\""));
  // the issue's case: returning the resin mid-task waits for consolidate_laminate
  const auto resin = execute("return_resin_to_storage");
  CHECK(resin.status == 409);
  CHECK_THAT(resin.message(), Catch::Contains("trigger consolidate_laminate"));
  // nothing started, nothing recorded as an operator decision
  CHECK(get("/api/robot")["busy"] == false);
  const auto decisions = get("/api/decisions")["decisions"];  // a copy: the reply is a temporary
  for (const auto& d : decisions) CHECK(d.value("origin", "") != "operator");
}

TEST_CASE("force needs a non-empty one-line reason") {
  CHECK(execute("return_roller_to_storage", R"({"force": true})").code() == "malformed_body");
  CHECK_THAT(execute("return_roller_to_storage", R"({"force": true})").message(), Catch::Contains("non-empty \"reason\""));
  CHECK(execute("return_roller_to_storage", R"({"force": true, "reason": "  "})").status == 400);
  CHECK(execute("return_roller_to_storage", R"({"force": true, "reason": 5})").status == 400);
  CHECK(execute("return_roller_to_storage", R"({"force": "yes", "reason": "x"})").status == 400);
  CHECK(execute("return_roller_to_storage", R"({"reason": "no force"})").status == 400);
  CHECK(execute("return_roller_to_storage", R"({"force": true, "reason": "a\nb"})").status == 400);
  CHECK(execute("return_roller_to_storage", R"({"force": true, "reason": ")" + std::string(600, 'r') + "\"}").status == 413);
  CHECK(execute("return_roller_to_storage", R"({"force": false})").code() == "refused");  // false: the gates apply
  CHECK(get("/api/robot")["busy"] == false);
}

TEST_CASE("a forced trigger starts, and the reason and what it overrode are in the decision") {
  const auto forced = execute("return_roller_to_storage", R"({"force": true, "reason": "roller needed back for cleaning"})");
  INFO(forced.body);
  REQUIRE(forced.status == 200);
  CHECK(forced.message() == "started 'return_roller_to_storage' (forced)");
  wait_for("/api/robot", [](const json& r) { return r["busy"] == true; });
  const json row = operator_row("return_roller_to_storage");
  REQUIRE(row.is_object());
  CHECK(row["forced"] == true);
  CHECK(row["force_reason"] == "roller needed back for cleaning");
  CHECK_THAT(row["overridden"].get<std::string>(), Catch::Contains("preconditions: roller.location == storage_area"));
  CHECK(row["trace"][0] == "manual: operator request, forced: roller needed back for cleaning");
  // a busy robot is never forced
  const auto busy = execute("move_roller_to_workplace", R"({"force": true, "reason": "again"})");
  CHECK(busy.status == 409);
  CHECK(busy.code() == "robot_busy");
  stop_and_wait_idle();
}

TEST_CASE("no repetition: a skill that ran is refused, then a passing trigger starts with its gates in the trace") {
  // return_roller_to_storage's run was cancelled by the stop: max_attempts (1) is used up.
  const auto again = execute("return_roller_to_storage");
  INFO(again.body);
  CHECK(again.status == 409);
  CHECK_THAT(again.message(), Catch::Contains("already ran ("));

  const auto started = execute("move_roller_to_workplace");
  INFO(started.body);
  REQUIRE(started.status == 200);
  CHECK(started.message() == "started 'move_roller_to_workplace'");
  const json row = operator_row("move_roller_to_workplace");
  REQUIRE(row.is_object());
  CHECK_FALSE(row.contains("forced"));
  CHECK_THAT(row["trace"][2].get<std::string>(), Catch::Contains("preconditions hold (roller.location == storage_area)"));
  stop_and_wait_idle();
}

TEST_CASE("unknown parameters and a wait beyond the bound are refused with the reason") {
  stop_and_wait_idle();  // whatever an earlier case left running
  const auto unknown = execute("wait", R"({"parameters": {"seconds": 1, "volume": 3}})");
  CHECK(unknown.status == 400);
  CHECK_THAT(unknown.message(), Catch::Contains("unknown parameter \"volume\" for skill 'wait'; it takes seconds (number)"));
  CHECK(execute("clean_table", R"({"parameters": {"seconds": 1}})").status == 400);

  for (const char* seconds : {"1e9", "3600.5", "1e300"}) {
    const auto long_wait = execute("wait", std::string(R"({"parameters": {"seconds": )") + seconds + "}}");
    INFO(seconds << ": " << long_wait.body);
    CHECK(long_wait.status == 422);
    CHECK(long_wait.code() == "rejected");
    CHECK_THAT(long_wait.message(), Catch::Contains("wait.prog"));  // the program's parser refused it
    if (std::string(seconds) != "1e300")
      CHECK_THAT(long_wait.message(), Catch::Contains("expected a duration of at most 3600 s"));
  }
  CHECK(get("/api/robot")["busy"] == false);
  const auto negative = execute("wait", R"({"parameters": {"seconds": -1}})");
  CHECK(negative.status == 422);
  CHECK_THAT(negative.message(), Catch::Contains("expected a duration >= 0"));
}
