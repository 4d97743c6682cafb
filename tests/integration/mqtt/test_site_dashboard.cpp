// aura-site (the site dashboard, docs/distributed.md "Site dashboard") as a user runs it:
// a child process against a real Mosquitto broker whose ACL lets the site's user only read
// aura/#. Two cells publish what `aura-host --mqtt-publish` does (status retained with a
// last will, decisions, snapshots), each as its own broker user. Asserted through
// GET /api/cells and /api/cells/<cell>:
//  - both cells appear, sorted, with their state, decision counts, the last decisions kept
//    (--decisions-kept), the snapshot's summary, and a malformed message counted;
//  - a cell whose client process is killed shows "offline" (its will); a silent running
//    cell turns stale after --stale-after, and a new message makes it fresh again;
//  - an unknown cell is 404, a POST 405; the page and its script are served;
//  - a second site started later learns both states from the retained statuses;
//  - after the broker is killed the site says so, and after its restart (same port) the
//    site is back with its subscriptions: a new decision arrives;
//  - over TLS (--ca, --cert, --key) it follows a cell through the broker's TLS listener;
//  - bad flags exit 2 naming the flag (a missing --ca file too); an address in use exits 1.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include "aura/mqtt/client.hpp"
#include "child_process.hpp"
#include "mosquitto_broker.hpp"
#include "temp_dir.hpp"
#include "test_certs.hpp"

using nlohmann::json;
using aura::test::BrokerUser;
using aura::test::MosquittoBroker;

namespace {

constexpr const char* kPasswordEnv = "AURA_TEST_SITE_PASSWORD";

std::vector<BrokerUser> users() {
  return {{"site", "site-secret", {"read aura/#"}},
          {"cell_a", "a-secret", {"readwrite aura/cell_a/#"}},
          {"cell_b", "b-secret", {"readwrite aura/cell_b/#"}}};
}

struct Answer {
  unsigned status = 0;
  std::string content_type, body;
  json body_json() const { return json::parse(body); }
};

Answer http(int port, boost::beast::http::verb method, const std::string& target) {
  namespace beast = boost::beast;
  boost::asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"),
                                                static_cast<unsigned short>(port)));
  beast::http::request<beast::http::string_body> req(method, target, 11);
  req.set(beast::http::field::host, "127.0.0.1:" + std::to_string(port));
  req.prepare_payload();
  beast::http::write(stream, req);
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> res;
  beast::http::read(stream, buffer, res);
  return {res.result_int(), std::string(res[beast::http::field::content_type]), res.body()};
}

Answer get(int port, const std::string& target) { return http(port, boost::beast::http::verb::get, target); }

// The cell named `name` in a /api/cells answer, or null.
json cell_of(const json& site, const std::string& name) {
  if (!site.is_object() || !site.contains("cells")) return nullptr;
  for (const json& c : site["cells"])
    if (c.value("cell", "") == name) return c;
  return nullptr;
}

// Polls GET /api/cells every 50 ms until `ready` holds (or 20 s pass); returns the last.
json wait_site(int port, const std::function<bool(const json&)>& ready, double seconds = 20.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  json last;
  do {
    last = get(port, "/api/cells").body_json();
    if (ready(last)) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < deadline);
  return last;
}

// A running aura-site: the port it printed, SIGTERM (exit 0) at the end.
struct SiteProcess {
  aura::test::ChildProcess process;
  int port = 0;

  SiteProcess(int broker_port, const std::filesystem::path& log_stem, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--listen",   "127.0.0.1:0", "--broker",     "127.0.0.1:" + std::to_string(broker_port),
                                     "--username", "site",        "--password-env", kPasswordEnv};
    args.insert(args.end(), extra.begin(), extra.end());
    process = aura::test::start_process(AURA_SITE_EXE, args, log_stem);
    const std::regex url(R"(site: http://127\.0\.0\.1:(\d+)/)");
    for (int i = 0; i < 1000 && port == 0; ++i) {
      std::smatch m;
      const std::string out = aura::test::slurp(process.out);
      if (std::regex_search(out, m, url)) port = std::stoi(m[1]);
      else std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (port != 0) return;
    stop();
    FAIL("aura-site printed no URL; stderr: " << aura::test::slurp(process.err));
  }
  ~SiteProcess() { stop(); }
  int stop() {
    if (process.pid <= 0) return 0;
    ::kill(process.pid, SIGTERM);
    const int rc = aura::test::wait_exit(process, 10.0);
    process.pid = -1;
    return rc;
  }
};

aura::mqtt::ClientOptions cell_options(int port, const std::string& cell, const std::string& password) {
  aura::mqtt::ClientOptions o;
  o.port = port;
  o.username = cell;
  o.password = password;
  o.will = aura::mqtt::Will{"aura/" + cell + "/status", json{{"cell", cell}, {"state", "offline"}}.dump(), 1, true};
  return o;
}

bool connected_within(const aura::mqtt::Client& client, double seconds = 20.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!client.connected() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return client.connected();
}

json status(const std::string& cell, const std::string& state, int decisions) {
  return {{"cell", cell}, {"state", state}, {"t", 3.0}, {"frames", 30}, {"decisions", decisions},
          {"last_decision", "EXECUTE_ACTION"}, {"published", 9}, {"publish_dropped", 0}};
}

json decision(const std::string& cell, const std::string& action, double t) {
  return {{"cell", cell}, {"t", t}, {"cycle", 7}, {"decision", "EXECUTE_ACTION"}, {"action", action},
          {"target", nullptr}, {"confidence", 0.9}, {"trace", json::array({"a long trace"})}};
}

// cell_b in a process of its own: status running, two decisions, then it waits to be killed.
pid_t start_cell_b(int port) {
  const pid_t child = ::fork();
  if (child != 0) return child;
  aura::mqtt::Client client(cell_options(port, "cell_b", "b-secret"), {});
  client.start();
  for (int i = 0; i < 2000 && !client.connected(); ++i) ::usleep(10000);
  client.publish("aura/cell_b/status", status("cell_b", "running", 2).dump(), 1, true);
  for (int i = 1; i <= 2; ++i)
    client.publish("aura/cell_b/decisions", decision("cell_b", "b" + std::to_string(i), i).dump(), 1, false);
  for (;;) ::pause();  // SIGKILL: no disconnect, so the broker publishes the will
}

}  // namespace

TEST_CASE("aura-site follows two cells, their wills, staleness and a broker restart") {
  MosquittoBroker broker(users());
  aura::test::TempDir dir;
  ::setenv(kPasswordEnv, "site-secret", 1);
  SiteProcess site(broker.port(), dir.path() / "site", {"--stale-after", "2", "--decisions-kept", "3"});

  const Answer page = get(site.port, "/");
  CHECK(page.status == 200);
  CHECK(page.content_type.find("text/html") == 0);
  CHECK(page.body.find("AURA site") != std::string::npos);
  CHECK(get(site.port, "/app.js").status == 200);
  CHECK(wait_site(site.port, [](const json& s) { return s["broker"].value("connected", false); })["broker"]["connected"] ==
        true);

  aura::mqtt::Client cell_a(cell_options(broker.port(), "cell_a", "a-secret"), {});
  cell_a.start();
  REQUIRE(connected_within(cell_a));
  REQUIRE(cell_a.publish("aura/cell_a/status", status("cell_a", "online", 0).dump(), 1, true));
  for (int i = 1; i <= 4; ++i)
    REQUIRE(cell_a.publish("aura/cell_a/decisions", decision("cell_a", "a" + std::to_string(i), i).dump(), 1, false));
  REQUIRE(cell_a.publish("aura/cell_a/decisions", "not json", 1, false));
  const json snapshot = {{"cycle", 42}, {"t", 4.5}, {"task", "hand_layup"},
                         {"state", {{"current_phase", "lay_up"}}}, {"robot", {{"id", "robot"}, {"status", "moving"}}},
                         {"steps", {{"add_resin", "completed"}, {"mix", "in_progress"}, {"roll", "pending"}}},
                         {"complete", false}, {"error", ""}};
  REQUIRE(cell_a.publish("aura/cell_a/snapshot", snapshot.dump(), 0, false));
  REQUIRE(cell_a.publish("aura/cell_a/status", status("cell_a", "running", 4).dump(), 1, true));
  const pid_t cell_b = start_cell_b(broker.port());

  const json both = wait_site(site.port, [](const json& s) {
    const json a = cell_of(s, "cell_a"), b = cell_of(s, "cell_b");
    return a.is_object() && b.is_object() && a["state"] == "running" && a["counts"]["decisions"] == 4 &&
           a["counts"]["snapshot"] == 1 && a["counts"]["invalid"] == 1 && b["state"] == "running" &&
           b["counts"]["decisions"] == 2;
  });
  INFO(both.dump(2));
  REQUIRE(both["cells"].size() == 2);
  CHECK(both["cells"][0]["cell"] == "cell_a");  // sorted by name
  const json a = cell_of(both, "cell_a");
  REQUIRE(a.is_object());
  CHECK(a["state"] == "running");
  CHECK(a["counts"]["decisions"] == 4);
  CHECK(a["counts"]["status"] == 2);
  CHECK(a["decisions"].size() == 3);  // --decisions-kept 3: a2..a4
  CHECK(a["decisions"][0]["action"] == "a2");
  CHECK(a["last_decision"]["action"] == "a4");
  CHECK_FALSE(a["last_decision"].contains("trace"));
  CHECK(a["status"]["decisions"] == 4);
  CHECK(a["last_invalid"].get<std::string>().find("aura/cell_a/decisions: not JSON") != std::string::npos);
  CHECK(a["snapshot"]["robot_status"] == "moving");
  CHECK(a["snapshot"]["phase"] == "lay_up");
  CHECK(a["snapshot"]["steps_completed"] == 1);
  CHECK(a["snapshot"]["steps_in_progress"] == 1);
  CHECK(a["snapshot"]["steps_total"] == 3);
  CHECK(a["snapshot"]["cycle"] == 42);
  CHECK(a["stale"] == false);
  CHECK(cell_of(both, "cell_b")["last_decision"]["action"] == "b2");

  const Answer one = get(site.port, "/api/cells/cell_b");
  CHECK(one.status == 200);
  CHECK(one.body_json()["cell"] == "cell_b");
  const Answer unknown = get(site.port, "/api/cells/cell_c");
  CHECK(unknown.status == 404);
  CHECK(unknown.body_json()["error"]["code"] == "not_found");
  CHECK(http(site.port, boost::beast::http::verb::post, "/api/cells").status == 405);
  CHECK(get(site.port, "/api/nothing").status == 404);

  // cell_b dies without disconnecting: the broker publishes its will.
  ::kill(cell_b, SIGKILL);
  ::waitpid(cell_b, nullptr, 0);
  const json offline = wait_site(site.port, [](const json& s) { return cell_of(s, "cell_b")["state"] == "offline"; });
  CHECK(cell_of(offline, "cell_b")["state"] == "offline");
  CHECK(cell_of(offline, "cell_a")["state"] == "running");

  // cell_a is silent past --stale-after 2; an offline cell is never stale.
  const json stale = wait_site(site.port, [](const json& s) { return cell_of(s, "cell_a")["stale"] == true; });
  CHECK(cell_of(stale, "cell_a")["stale"] == true);
  CHECK(cell_of(stale, "cell_a")["age_s"].get<double>() > 2.0);
  CHECK(cell_of(stale, "cell_b")["stale"] == false);
  REQUIRE(cell_a.publish("aura/cell_a/status", status("cell_a", "running", 4).dump(), 1, true));
  const json fresh = wait_site(site.port, [](const json& s) { return cell_of(s, "cell_a")["stale"] == false; });
  CHECK(cell_of(fresh, "cell_a")["stale"] == false);

  {  // a site started now learns the states from the broker's retained statuses
    SiteProcess late(broker.port(), dir.path() / "late");
    const json learnt = wait_site(late.port, [](const json& s) { return s["cells"].size() == 2; });
    CHECK(cell_of(learnt, "cell_a")["state"] == "running");
    CHECK(cell_of(learnt, "cell_b")["state"] == "offline");
    CHECK(cell_of(learnt, "cell_a")["counts"]["decisions"] == 0);
    CHECK(late.stop() == 0);
  }

  // The broker goes away and comes back on the same port.
  broker.kill();
  const json away = wait_site(site.port, [](const json& s) { return s["broker"]["connected"] == false; });
  CHECK(away["broker"]["connected"] == false);
  CHECK(away["cells"].size() == 2);  // what the site knew stays
  broker.start();
  const json back = wait_site(site.port, [](const json& s) { return s["broker"]["connected"] == true; });
  CHECK(back["broker"]["connected"] == true);
  REQUIRE(connected_within(cell_a));
  // The site renews its subscriptions as it connects, maybe just after it says so: a
  // decision published before the broker took them is lost, so publish until one lands.
  const auto has_a5 = [](const json& s) { return cell_of(s, "cell_a")["counts"]["decisions"] >= 5; };
  json after;
  for (int i = 0; i < 10 && !has_a5(after); ++i) {
    REQUIRE(cell_a.publish("aura/cell_a/decisions", decision("cell_a", "a5", 5).dump(), 1, false));
    after = wait_site(site.port, has_a5, 1.0);
  }
  CHECK(has_a5(after));
  CHECK(cell_of(after, "cell_a")["last_decision"]["action"] == "a5");
  CHECK(site.stop() == 0);
}

TEST_CASE("aura-site follows a cell over TLS") {
  aura::test::TempDir dir;
  const aura::test::TestCa ca(dir.path() / "pki", "site");
  const auto server = ca.issue("broker", true);
  const auto site_cert = ca.issue("site", false);
  const auto cell_cert = ca.issue("cell_a", false);
  MosquittoBroker broker(users(), "", aura::test::BrokerTls{ca.ca_file(), server.cert_file, server.key_file, true});
  ::setenv(kPasswordEnv, "site-secret", 1);
  SiteProcess site(broker.tls_port(), dir.path() / "site",
                   {"--ca", ca.ca_file().string(), "--cert", site_cert.cert_file.string(), "--key",
                    site_cert.key_file.string()});
  aura::mqtt::ClientOptions o = cell_options(broker.tls_port(), "cell_a", "a-secret");
  o.tls = aura::mqtt::Tls{ca.ca_file().string(), cell_cert.cert_file.string(), cell_cert.key_file.string()};
  aura::mqtt::Client cell(o, {});
  cell.start();
  REQUIRE(connected_within(cell));
  REQUIRE(cell.publish("aura/cell_a/status", status("cell_a", "running", 1).dump(), 1, true));
  REQUIRE(cell.publish("aura/cell_a/decisions", decision("cell_a", "fetch", 1.0).dump(), 1, false));
  const json seen = wait_site(site.port, [](const json& s) {
    const json a = cell_of(s, "cell_a");
    return s["broker"].value("connected", false) && a.is_object() && a["state"] == "running" &&
           a["counts"]["decisions"] == 1;
  });
  INFO(seen.dump(2));
  CHECK(seen["broker"]["connected"] == true);
  CHECK(cell_of(seen, "cell_a")["counts"]["decisions"] == 1);
  CHECK(site.stop() == 0);
}

TEST_CASE("aura-site: bad flags name the flag; an address in use is an error") {
  MosquittoBroker broker(users());
  aura::test::TempDir dir;
  ::unsetenv("AURA_TEST_SITE_UNSET");
  struct Case {
    std::vector<std::string> args;
    int rc;
    std::string says;
  };
  const std::string in_use = "127.0.0.1:" + std::to_string(broker.port());
  const std::vector<Case> cases = {
      {{"--broker", "127.0.0.1:0"}, 2, "--broker: found port \"0\""},
      {{"--broker", ":1883"}, 2, "expected HOST:PORT"},
      {{"--listen", "site.local:80"}, 2, "--listen site.local:80: \"site.local\" is not an IP address"},
      {{"--username", "site", "--password-env", "AURA_TEST_SITE_UNSET"}, 2, "AURA_TEST_SITE_UNSET is not set"},
      {{"--prefix", "aura/#"}, 2, "--prefix: found \"aura/#\""},
      {{"--stale-after", "0"}, 2, "--stale-after: found 0"},
      {{"--ca", "/nonexistent/ca.pem"}, 2, "--ca: cannot read '/nonexistent/ca.pem'"},
      {{"--listen", in_use}, 1, "cannot listen on " + in_use},
  };
  int n = 0;
  for (const Case& c : cases) {
    const auto p = aura::test::start_process(AURA_SITE_EXE, c.args, dir.path() / ("bad" + std::to_string(n++)));
    const int rc = aura::test::wait_exit(p, 10.0);
    const std::string err = aura::test::slurp(p.err);
    INFO(c.args.front() << " " << c.args.back() << ": " << err);
    CHECK(rc == c.rc);
    CHECK(err.find(c.says) != std::string::npos);
  }
}
