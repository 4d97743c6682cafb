// The site dashboard's cell book (aura/site/cell_book.hpp) without a broker: which topics
// it takes (a prefix of several levels, nothing else), states and the offline will merged
// into the last status, staleness on its own clock, malformed messages counted, an empty
// retained status forgetting the cell, the snapshot summary's types; and the site's flag
// parsers (aura/site/site.hpp).
#include <catch2/catch.hpp>

#include <chrono>

#include "aura/site/cell_book.hpp"
#include "aura/site/site.hpp"

using aura::site::CellBook;
using nlohmann::json;

namespace {

aura::mqtt::Message message(const std::string& topic, const std::string& payload, bool retain = false) {
  return {topic, payload, 1, retain};
}

const CellBook::Clock::time_point t0{};

CellBook::Clock::time_point at(double s) {
  return t0 + std::chrono::duration_cast<CellBook::Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

TEST_CASE("cell book: only <prefix>/<cell>/{status,decisions,snapshot} are taken") {
  CellBook book({"site1/aura", 20, 10.0});
  book.add(message("site1/aura/cell_a/status", R"({"state": "running"})"), at(0));
  book.add(message("aura/cell_b/status", R"({"state": "running"})"), at(0));          // another prefix
  book.add(message("site1/aura/cell_c/evidence/x", R"({"state": "running"})"), at(0));  // too deep
  book.add(message("site1/aura/cell_d/api_reply", R"({})"), at(0));                     // another leaf
  book.add(message("site1/aura//status", R"({"state": "running"})"), at(0));            // no cell
  const json cells = book.cells_json(at(1));
  REQUIRE(cells.size() == 1);
  CHECK(cells[0]["cell"] == "cell_a");
  CHECK(book.messages() == 1);
  CHECK_FALSE(book.cell_json("cell_b", at(1)));
}

TEST_CASE("cell book: states, the will merged into the last status, staleness") {
  CellBook book({"aura", 2, 5.0});
  book.add(message("aura/a/decisions", R"({"t": 1, "decision": "WAIT", "trace": ["x"]})"), at(0));
  CHECK(book.cell_json("a", at(0)).value()["state"] == "unknown");
  book.add(message("aura/a/status", R"({"cell": "a", "state": "running", "t": 4.0, "decisions": 3})", true), at(1));
  for (const char* action : {"s2", "s3"})
    book.add(message("aura/a/decisions", json{{"t", 2}, {"decision", "EXECUTE_ACTION"}, {"action", action}}.dump()), at(1));
  json a = book.cell_json("a", at(2)).value();
  CHECK(a["state"] == "running");
  CHECK(a["counts"]["decisions"] == 3);
  REQUIRE(a["decisions"].size() == 2);  // decisions_kept 2
  CHECK(a["decisions"][0]["action"] == "s2");
  CHECK(a["last_decision"]["action"] == "s3");
  CHECK(a["age_s"].get<double>() == Approx(1.0));
  CHECK(a["stale"] == false);
  CHECK(book.cell_json("a", at(6.5)).value()["stale"] == true);  // running, silent 5.5 s > 5

  book.add(message("aura/a/status", R"({"cell": "a", "state": "offline"})", true), at(7));
  a = book.cell_json("a", at(20)).value();
  CHECK(a["state"] == "offline");
  CHECK(a["stale"] == false);  // an offline cell is not expected to talk
  CHECK(a["status"]["t"] == 4.0);  // what the run said last stays
  CHECK(a["status"]["state"] == "offline");

  book.add(message("aura/a/status", R"({"cell": "a", "state": "online", "t": 0.0})", true), at(21));
  CHECK_FALSE(book.cell_json("a", at(21)).value()["status"].contains("decisions"));  // a new run: replaced
}

TEST_CASE("cell book: malformed messages are counted; an empty retained status forgets the cell") {
  CellBook book({"aura", 20, 10.0});
  book.add(message("aura/a/status", R"({"state": "running"})"), at(0));
  book.add(message("aura/a/status", R"({"state": "exploded"})"), at(1));
  book.add(message("aura/a/decisions", "[1, 2]"), at(1));
  book.add(message("aura/a/snapshot", "{nope"), at(1));
  json a = book.cell_json("a", at(1)).value();
  CHECK(a["state"] == "running");
  CHECK(a["counts"]["invalid"] == 3);
  CHECK(a["counts"]["status"] == 1);
  CHECK(a["last_invalid"] == "aura/a/snapshot: not JSON");
  CHECK(a["snapshot"].is_null());
  book.add(message("aura/a/status", "", true), at(2));
  CHECK_FALSE(book.cell_json("a", at(2)));
  CHECK(book.cells_json(at(2)).empty());
}

TEST_CASE("cell book: the snapshot summary takes only fields of the expected type") {
  const json full = aura::site::snapshot_summary(
      {{"t", 12.5}, {"cycle", 42}, {"task", "hand_layup"}, {"complete", false}, {"error", ""},
       {"robot", {{"status", "busy"}}}, {"state", {{"current_phase", "lay_up"}}},
       {"steps", {{"a", "completed"}, {"b", "completed"}, {"c", "in_progress"}, {"d", "pending"}}}});
  CHECK(full == json{{"t", 12.5}, {"cycle", 42}, {"task", "hand_layup"}, {"complete", false}, {"error", ""},
                     {"robot_status", "busy"}, {"phase", "lay_up"}, {"steps_completed", 2},
                     {"steps_in_progress", 1}, {"steps_total", 4}});
  const json odd = aura::site::snapshot_summary(
      {{"t", "soon"}, {"robot", "arm"}, {"state", {{"current_phase", 3}}}, {"steps", json::array()}});
  CHECK(odd == json::object());
}

TEST_CASE("site flags: --broker and --prefix") {
  const auto parse = [](const char* spec) { return aura::mqtt::parse_broker_address(spec, "--broker"); };
  CHECK(parse("broker.local") == std::pair<std::string, int>{"broker.local", 1883});
  CHECK(parse("10.0.0.5:8883") == std::pair<std::string, int>{"10.0.0.5", 8883});
  CHECK_THROWS_WITH(parse("host:"), Catch::Contains("expected 1..65535"));
  CHECK_THROWS_WITH(parse("host:70000"), Catch::Contains("expected 1..65535"));
  CHECK_THROWS_WITH(parse(":1883"), Catch::Contains("expected HOST:PORT"));
  CHECK_NOTHROW(aura::site::check_prefix("site1/aura"));
  for (const char* bad : {"", "/aura", "aura/", "a//b", "aura/+", "#"})
    CHECK_THROWS_WITH(aura::site::check_prefix(bad), Catch::Contains("--prefix"));
}
