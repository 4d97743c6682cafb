// The built aura_sim_poses.so through the C ABI: poses as source events and as real UDP
// datagrams on loopback become location evidence; a bad datagram is logged, not fatal.
#include <arpa/inet.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <aura/plugin.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

namespace {

struct TestHost {
  std::string task;
  std::mutex mutex;  // the listener thread emits
  std::vector<std::string> evidence;
  std::vector<std::string> logs;
};

TestHost* host_of(aura_host_context* ctx) { return reinterpret_cast<TestHost*>(ctx); }

aura_host_api make_api() {
  aura_host_api api{};
  api.struct_size = sizeof(aura_host_api);
  api.abi_major = AURA_ABI_VERSION_MAJOR;
  api.abi_minor = AURA_ABI_VERSION_MINOR;
  api.log = [](aura_host_context* ctx, aura_log_level, aura_string_view m) {
    std::lock_guard lock(host_of(ctx)->mutex);
    host_of(ctx)->logs.emplace_back(m.data, m.size);
  };
  api.now_ns = [](aura_host_context*) -> std::int64_t { return 0; };
  api.emit_evidence = [](aura_host_context* ctx, aura_string_view patch) -> aura_status {
    std::lock_guard lock(host_of(ctx)->mutex);
    host_of(ctx)->evidence.emplace_back(patch.data, patch.size);
    return AURA_OK;
  };
  api.read_task = [](aura_host_context* ctx, aura_string_callback cb, void* user) -> aura_status {
    const std::string& t = host_of(ctx)->task;
    cb(user, {t.data(), t.size()});
    return AURA_OK;
  };
  return api;
}

const aura_plugin_descriptor* load_descriptor() {
  const std::string path = std::string(AURA_BINARY_DIR) + "/lib/aura/plugins/aura_sim_poses.so";
  static void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) FAIL("dlopen " << path << ": " << dlerror());
  auto entry = reinterpret_cast<aura_plugin_entry_fn>(dlsym(handle, AURA_PLUGIN_ENTRY_NAME));
  REQUIRE(entry);
  return entry(AURA_ABI_VERSION_MAJOR, AURA_ABI_VERSION_MINOR);
}

std::string task_json() {
  return nlohmann::json{{"scene",
                         {{"regions", {{{"id", "table"}}, {{"id", "basket"}}}},
                          {"objects", {{{"id", "red_cuboid_1"}}}}}}}
      .dump();
}

// A free loopback UDP port: bind to 0, read it back, close.
int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

void send_datagram(int port, const std::string& text) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::sendto(fd, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  ::close(fd);
}

std::string pose(double x, double y) {
  return nlohmann::json{{"type", "object_poses"}, {"poses", {{"red_cuboid_1", {{"position", {x, y, 0.0}}}}}}}.dump();
}

std::string config_json(const std::string& listen) {
  nlohmann::json c = {{"objects", {"red_cuboid_1"}},
                      {"regions", {{"table", {{"center_m", {0, 0}}, {"size_m", {1, 1}}}},
                                   {"basket", {{"center_m", {2, 0}}, {"size_m", {0.5, 0.5}}}}}}};
  if (!listen.empty()) c["listen"] = listen;
  return c.dump();
}

}  // namespace

TEST_CASE("sim_poses plugin: source events become location evidence", "[sim_poses][plugin]") {
  const aura_plugin_descriptor* d = load_descriptor();
  REQUIRE(d->kind == AURA_KIND_MONITOR);
  TestHost host{task_json(), {}, {}, {}};
  const aura_host_api api = make_api();
  const std::string config = config_json("");
  aura_instance* self = nullptr;
  REQUIRE(d->create(&api, reinterpret_cast<aura_host_context*>(&host), {config.data(), config.size()}, &self) == AURA_OK);
  REQUIRE(d->monitor->start(self) == AURA_OK);
  const std::string utterance = R"({"type": "utterance", "text": "hello"})";
  CHECK(d->monitor->on_event(self, {utterance.data(), utterance.size()}) == AURA_OK);  // not a pose: ignored
  const std::string e = pose(2.0, 0.1);
  CHECK(d->monitor->on_event(self, {e.data(), e.size()}) == AURA_OK);
  REQUIRE(d->monitor->stop(self) == AURA_OK);
  d->destroy(self);
  REQUIRE(host.evidence.size() == 1);
  CHECK(nlohmann::json::parse(host.evidence[0])["objects"]["red_cuboid_1"]["location"] == "basket");
}

TEST_CASE("sim_poses plugin: UDP datagrams on loopback become evidence; a bad one is logged", "[sim_poses][plugin]") {
  const aura_plugin_descriptor* d = load_descriptor();
  TestHost host{task_json(), {}, {}, {}};
  const aura_host_api api = make_api();
  const int port = free_udp_port();
  const std::string config = config_json("127.0.0.1:" + std::to_string(port));
  aura_instance* self = nullptr;
  REQUIRE(d->create(&api, reinterpret_cast<aura_host_context*>(&host), {config.data(), config.size()}, &self) == AURA_OK);
  REQUIRE(d->monitor->start(self) == AURA_OK);
  send_datagram(port, "{not json");
  send_datagram(port, pose(0.1, 0.1));
  send_datagram(port, pose(2.1, 0.0));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    {
      std::lock_guard lock(host.mutex);
      if (host.evidence.size() >= 2 || std::chrono::steady_clock::now() > deadline) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(d->monitor->stop(self) == AURA_OK);
  d->destroy(self);
  REQUIRE(host.evidence.size() == 2);
  CHECK(nlohmann::json::parse(host.evidence[0])["objects"]["red_cuboid_1"]["location"] == "table");
  CHECK(nlohmann::json::parse(host.evidence[1])["objects"]["red_cuboid_1"]["location"] == "basket");
  REQUIRE_FALSE(host.logs.empty());
  CHECK_THAT(host.logs[0], Catch::Contains("sim_poses: dropped a datagram") && Catch::Contains("not JSON"));
}

TEST_CASE("sim_poses plugin: a listen address it cannot use fails create with the reason", "[sim_poses][plugin]") {
  const aura_plugin_descriptor* d = load_descriptor();
  TestHost host{task_json(), {}, {}, {}};
  const aura_host_api api = make_api();
  const std::string config = config_json("256.0.0.1:9000");
  aura_instance* self = nullptr;
  CHECK(d->create(&api, reinterpret_cast<aura_host_context*>(&host), {config.data(), config.size()}, &self) ==
        AURA_INVALID_ARGUMENT);
  const aura_string_view why = d->last_error(nullptr);
  CHECK_THAT(std::string(why.data, why.size), Catch::Contains("is not IPv4-ADDRESS:PORT"));
}

TEST_CASE("sim_poses plugin: object_attributes events become attribute evidence; a bad one is logged",
          "[sim_poses][plugin][attributes]") {
  const aura_plugin_descriptor* d = load_descriptor();
  TestHost host{nlohmann::json{{"scene",
                                {{"regions", {{{"id", "counter"}}}},
                                 {"objects", {{{"id", "kettle"}, {"attributes", {{"lid", "closed"}, {"filled", false}}}}}}}}}
                    .dump(),
                {}, {}, {}};
  const aura_host_api api = make_api();
  const std::string config = R"({"attributes": {"kettle": ["lid", "filled"]}})";
  aura_instance* self = nullptr;
  REQUIRE(d->create(&api, reinterpret_cast<aura_host_context*>(&host), {config.data(), config.size()}, &self) == AURA_OK);
  REQUIRE(d->monitor->start(self) == AURA_OK);
  const std::string bad = R"({"type": "object_attributes", "attributes": {"kettle": {"lid": 1}}})";
  CHECK(d->monitor->on_event(self, {bad.data(), bad.size()}) == AURA_OK);
  const std::string good = R"({"type": "object_attributes", "t": 2.5, "attributes": {"kettle": {"lid": "open", "filled": true}}})";
  CHECK(d->monitor->on_event(self, {good.data(), good.size()}) == AURA_OK);
  REQUIRE(d->monitor->stop(self) == AURA_OK);
  d->destroy(self);
  REQUIRE(host.evidence.size() == 1);
  CHECK(nlohmann::json::parse(host.evidence[0]) ==
        nlohmann::json{{"t", 2.5}, {"objects", {{"kettle", {{"lid", "open"}, {"filled", true}}}}}});
  REQUIRE(host.logs.size() == 1);
  CHECK_THAT(host.logs[0], Catch::Contains("/attributes/kettle/lid: found 1, expected a string"));
}
