// aura-site: the site dashboard, every cell that publishes on one broker (aura-host
// --mqtt-publish), read-only (aura/site/site.hpp, docs/distributed.md "Site dashboard").
// A thin main: it parses the command line, prints the page's URL on stdout and serves
// until SIGINT or SIGTERM (exit 0). Bad flags exit 2 with the reason on stderr.
#include <pthread.h>
#include <signal.h>

#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "aura/site/site.hpp"

namespace {

struct Flags {
  std::string listen = "127.0.0.1:8090";
  std::string broker = "127.0.0.1:1883";
  std::string prefix = "aura";
  std::string username, password_env;
  bool tls = false, tls_insecure = false;
  std::string ca, cert, key;
  std::vector<std::string> allowed_hosts;
  std::size_t decisions_kept = 20;
  double stale_after_s = 10.0;
  std::string log_level = "info";
};

void add_options(CLI::App& app, Flags& f) {
  app.add_option("--listen", f.listen, "HOST:PORT to serve the page and /api/cells on (default 127.0.0.1:8090; "
                                       "port 0: any free one)");
  app.add_option("--broker", f.broker, "the MQTT broker, HOST:PORT (default 127.0.0.1:1883)");
  app.add_option("--prefix", f.prefix, "the cells' topic prefix (default aura: aura/<cell>/status, ...)");
  app.add_option("--username", f.username, "the broker user (it needs read access to <prefix>/#)");
  app.add_option("--password-env", f.password_env, "read the broker password from this environment variable")
      ->needs("--username");
  app.add_flag("--tls", f.tls, "connect over TLS, the broker's certificate checked against the system's CAs (or --ca's)");
  app.add_option("--ca", f.ca, "connect over TLS, trusting the CAs in this PEM FILE");
  app.add_option("--cert", f.cert, "over TLS, present this PEM client certificate FILE (with --key)");
  app.add_option("--key", f.key, "with --cert: the client certificate's unencrypted PEM key FILE")->needs("--cert");
  app.add_flag("--tls-insecure", f.tls_insecure, "over TLS, skip the check that the broker's certificate names HOST");
  app.add_option("--allow-host", f.allowed_hosts,
                 "a host name the page may be reached by besides the address (repeatable), e.g. site.local");
  app.add_option("--decisions-kept", f.decisions_kept, "decisions kept per cell (default 20)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000}));
  app.add_option("--stale-after", f.stale_after_s,
                 "seconds without a message after which an online or running cell is shown stale (default 10)");
  app.add_option("--log-level", f.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
}

// The options from the flags; throws std::invalid_argument naming the flag.
aura::site::SiteOptions site_options(const Flags& f) {
  aura::site::SiteOptions o;
  std::tie(o.http.address, o.http.port) = aura::api::parse_listen_address(f.listen, "--listen");
  o.http.allowed_hosts = f.allowed_hosts;
  std::tie(o.broker.host, o.broker.port) = aura::mqtt::parse_broker_address(f.broker, "--broker");
  o.broker.username = f.username;
  if (!f.password_env.empty()) {
    const char* password = std::getenv(f.password_env.c_str());
    if (password == nullptr)
      throw std::invalid_argument("--password-env: the environment variable " + f.password_env + " is not set");
    o.broker.password = password;
  }
  if (f.tls || f.tls_insecure || !f.ca.empty() || !f.cert.empty()) {
    o.broker.tls = aura::mqtt::Tls{f.ca, f.cert, f.key, f.tls_insecure};
    if (const auto problem = aura::mqtt::check_tls(*o.broker.tls)) {
      const char* flag = problem->field == "ca_file" ? "--ca" : problem->field == "cert_file" ? "--cert" : "--key";
      throw std::invalid_argument(std::string(flag) + ": " + problem->message);
    }
  }
  if (!(f.stale_after_s > 0.0))
    throw std::invalid_argument("--stale-after: found " + std::to_string(f.stale_after_s) + ", expected seconds > 0");
  aura::site::check_prefix(f.prefix);
  o.book.prefix = f.prefix;
  o.book.decisions_kept = f.decisions_kept;
  o.book.stale_after_s = f.stale_after_s;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aura-site: a read-only dashboard of every AURA cell publishing on an MQTT broker "
               "(aura-host --mqtt-publish): state, decisions, snapshots, in a browser and as JSON."};
  Flags flags;
  add_options(app, flags);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("aura-site"));  // stdout is the URL alone
  spdlog::set_level(spdlog::level::from_str(flags.log_level));
  aura::site::SiteOptions options;
  try {
    options = site_options(flags);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  // Every thread the site starts inherits this mask, so the signals reach sigwait below.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);
  try {
    aura::site::Site site(std::move(options));
    std::cout << "site: " << site.url() << std::endl;
    int received = 0;
    sigwait(&signals, &received);
    spdlog::info("site: {}, stopping", received == SIGINT ? "SIGINT" : "SIGTERM");
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
