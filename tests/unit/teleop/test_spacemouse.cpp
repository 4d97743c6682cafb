// aura_teleop's SpaceMouse through the real libspnav, against a fake spacenavd that speaks
// the daemon's UNIX-socket protocol (tests/support/fake_spacenavd.hpp): the twist from a
// reading (deadband, scaling, clamping, the axis mapping), the protocol-v1 handshake and what
// libspnav sends (client name, event mask, device name), motion and button events in the
// callback, the stream repeated at rate_hz, a removed device and a daemon that hangs up,
// clear errors without a daemon, and libspnav's one connection per process.
#include <catch2/catch.hpp>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "aura/teleop/spacemouse.hpp"
#include "fake_spacenavd.hpp"
#include "temp_dir.hpp"

using aura::teleop::SpaceMouse;
using aura::teleop::SpaceMouseConfig;
using aura::teleop::SpaceMouseUpdate;
using aura::teleop::twist_from_axes;
using aura::test::FakeSpacenavd;
using aura::test::FakeSpnavClient;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

// Longer than one 24-byte SET_NAME chunk.
constexpr const char* kClientName = "aura unit test: test_spacemouse";

struct Received {
  SpaceMouseUpdate update;
  Clock::time_point at;
};

// Every update the callback got, with when it got it.
class Recorder {
 public:
  SpaceMouse::Callback callback() {
    return [this](const SpaceMouseUpdate& update) {
      std::lock_guard lock(mutex_);
      received_.push_back({update, Clock::now()});
      changed_.notify_all();
    };
  }
  bool wait_for(const std::function<bool(const std::vector<Received>&)>& ready,
                std::chrono::milliseconds timeout = 5s) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return ready(received_); });
  }
  std::vector<Received> all() const {
    std::lock_guard lock(mutex_);
    return received_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Received> received_;
};

SpaceMouseConfig config_for(const FakeSpacenavd& fake, double rate_hz = 100.0) {
  SpaceMouseConfig config;
  config.socket = fake.socket_path();
  config.client_name = kClientName;
  config.rate_hz = rate_hz;
  return config;
}

const FakeSpnavClient* named(const std::vector<FakeSpnavClient>& clients, const std::string& name) {
  const auto it =
      std::find_if(clients.begin(), clients.end(), [&](const FakeSpnavClient& c) { return c.name == name; });
  return it == clients.end() ? nullptr : &*it;
}

auto carrying(const std::array<int, 6>& axes) {
  return [axes](const Received& r) { return r.update.axes == axes; };
}

bool any_with(const std::vector<Received>& all, const std::array<int, 6>& axes) {
  return std::any_of(all.begin(), all.end(), carrying(axes));
}

}  // namespace

TEST_CASE("twist_from_axes: deadband, scaling and clamping per axis", "[teleop]") {
  SpaceMouseConfig config;
  config.full_scale = 400.0;
  config.deadband = 0.1;
  config.max_linear_velocity = 0.2;
  config.max_angular_velocity = 0.8;
  config.axis_map = {0, 1, 2, 3, 4, 5};
  config.axis_sign = {1, 1, 1, 1, 1, 1};

  CHECK(twist_from_axes({0, 0, 0, 0, 0, 0}, config).isZero(0.0));
  // Up to the deadband's edge (40 of 400) is zero; just above it the output starts near 0.
  CHECK(twist_from_axes({39, -39, 40, -40, 0, 0}, config).isZero(0.0));
  const auto edge = twist_from_axes({41, 0, 0, 0, 0, -41}, config);
  CHECK(edge[0] == Approx(0.2 * (41.0 / 400.0 - 0.1) / 0.9));
  CHECK(edge[0] < 0.001);
  CHECK(edge[5] == Approx(-0.8 * (41.0 / 400.0 - 0.1) / 0.9));
  // Halfway between the deadband and full scale is half the maximum; full scale the maximum;
  // beyond it (and the extremes of int) clamped to the maximum.
  const auto t = twist_from_axes({220, -220, 400, 220, -800, INT_MAX}, config);
  CHECK(t[0] == Approx(0.1));
  CHECK(t[1] == Approx(-0.1));
  CHECK(t[2] == Approx(0.2));
  CHECK(t[3] == Approx(0.4));
  CHECK(t[4] == Approx(-0.8));
  CHECK(t[5] == Approx(0.8));
  CHECK(twist_from_axes({INT_MIN, 0, 0, 0, 0, 0}, config)[0] == Approx(-0.2));
}

TEST_CASE("twist_from_axes: the default mapping onto the robot base frame, and custom signs", "[teleop]") {
  const SpaceMouseConfig defaults;
  // Device axis (x right, y up, z away; rx ry rz about them) -> robot component and sign.
  struct Row {
    int device_axis;
    int robot_axis;
    double value;
  };
  const Row rows[] = {{0, 1, -0.1}, {1, 2, 0.1}, {2, 0, 0.1}, {3, 4, -0.4}, {4, 5, 0.4}, {5, 3, 0.4}};
  for (const Row& row : rows) {
    std::array<int, 6> axes{};
    axes[static_cast<std::size_t>(row.device_axis)] = 350;
    const auto twist = twist_from_axes(axes, defaults);
    INFO("device axis " << row.device_axis);
    for (int i = 0; i < 6; ++i) CHECK(twist[i] == Approx(i == row.robot_axis ? row.value : 0.0).margin(1e-12));
  }
  SpaceMouseConfig facing = defaults;  // an operator facing the robot
  facing.axis_sign = {-1, 1, 1, -1, 1, 1};
  const auto twist = twist_from_axes({350, 0, 350, 0, 0, 350}, facing);
  CHECK(twist[0] == Approx(-0.1));
  CHECK(twist[1] == Approx(0.1));
  CHECK(twist[3] == Approx(-0.4));
}

TEST_CASE("SpaceMouseConfig: out-of-range fields are refused by name", "[teleop]") {
  const auto refused = [](const std::function<void(SpaceMouseConfig&)>& change, const std::string& field) {
    SpaceMouseConfig config;
    change(config);
    INFO(field);
    CHECK_THROWS_WITH(aura::teleop::validate(config), Catch::Contains(field));
    CHECK_THROWS_AS(twist_from_axes({}, config), std::invalid_argument);
    CHECK_THROWS_AS(SpaceMouse(config, [](const SpaceMouseUpdate&) {}), std::invalid_argument);
  };
  refused([](SpaceMouseConfig& c) { c.full_scale = 0.0; }, "full_scale");
  refused([](SpaceMouseConfig& c) { c.deadband = 1.0; }, "deadband");
  refused([](SpaceMouseConfig& c) { c.deadband = -0.1; }, "deadband");
  refused([](SpaceMouseConfig& c) { c.max_linear_velocity = std::numeric_limits<double>::quiet_NaN(); },
          "max_linear_velocity");
  refused([](SpaceMouseConfig& c) { c.max_angular_velocity = -1.0; }, "max_angular_velocity");
  refused([](SpaceMouseConfig& c) { c.rate_hz = 0.0; }, "rate_hz");
  refused([](SpaceMouseConfig& c) { c.axis_map[2] = 6; }, "axis_map[2]");
  refused([](SpaceMouseConfig& c) { c.axis_sign[4] = 0; }, "axis_sign[4]");
  CHECK_NOTHROW(aura::teleop::validate(SpaceMouseConfig{}));
  CHECK_THROWS_WITH(SpaceMouse(SpaceMouseConfig{}, nullptr), Catch::Contains("callback"));
}

TEST_CASE("SpaceMouse: libspnav's protocol-v1 handshake with the daemon", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  ::setenv("SPNAV_SOCKET", "/nonexistent/elsewhere.sock", 1);
  {
    SpaceMouse mouse(config_for(fake), recorder.callback());
    const char* env = std::getenv("SPNAV_SOCKET");
    CHECK(std::string(env != nullptr ? env : "") == "/nonexistent/elsewhere.sock");  // restored
    CHECK(mouse.connected());
    CHECK(mouse.protocol() == 1);
    CHECK(mouse.socket() == fake.socket_path());
    CHECK(mouse.device() == std::string("spacemouse: ") + FakeSpacenavd::kDeviceName);

    REQUIRE(fake.wait_for([](const std::vector<FakeSpnavClient>& c) { return named(c, kClientName) != nullptr; }));
    const auto clients = fake.clients();
    const FakeSpnavClient& client = *named(clients, kClientName);
    CHECK(client.requested_protocol == 1);
    CHECK(client.protocol == 1);
    CHECK(client.evmask == (FakeSpacenavd::kEvmaskMotion | FakeSpacenavd::kEvmaskButton | FakeSpacenavd::kEvmaskDev));
    // libspnav 1.0: SET_NAME in two chunks without REQ_TAG, then SET_EVMASK and DEV_NAME with it.
    CHECK(client.requests == std::vector<std::int32_t>{0x1000, 0x1000, 0x7faa1003, 0x7faa2000});
    // The constructor's own probe came first and hung up without a word.
    CHECK(clients.front().requested_protocol == -1);
    CHECK_FALSE(clients.front().connected);

    // The stream starts without any event: deadman up, zero twist.
    REQUIRE(recorder.wait_for([](const std::vector<Received>& all) { return !all.empty(); }));
    const SpaceMouseUpdate first = recorder.all().front().update;
    CHECK(first.input.deadman);
    CHECK(first.input.twist.isZero(0.0));
    CHECK(first.input.device == mouse.device());
    CHECK_FALSE(first.lost);
    CHECK_FALSE(first.button);
  }
  ::unsetenv("SPNAV_SOCKET");
  CHECK(fake.wait_for([](const std::vector<FakeSpnavClient>& c) {
    const FakeSpnavClient* client = named(c, kClientName);
    return client != nullptr && !client->connected;
  }));
}

TEST_CASE("SpaceMouse: a motion event becomes a twist in the robot base frame", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  ::unsetenv("SPNAV_SOCKET");
  SpaceMouse mouse(config_for(fake), recorder.callback());
  CHECK(std::getenv("SPNAV_SOCKET") == nullptr);  // left unset, as it was
  const std::array<int, 6> reading{100, -200, 175, 0, 0, 350};
  REQUIRE(fake.send_motion(reading, 16) == 1);
  REQUIRE(recorder.wait_for([&](const std::vector<Received>& all) { return any_with(all, reading); }));
  const auto all = recorder.all();
  const SpaceMouseUpdate& update = std::find_if(all.begin(), all.end(), carrying(reading))->update;
  // vx = z, vy = -x, vz = y, wx = rz, wy = -rx, wz = ry; (|r| / 350 - 0.05) / 0.95 of the max.
  CHECK(update.input.twist[0] == Approx(0.0473684));
  CHECK(update.input.twist[1] == Approx(-0.0248120));
  CHECK(update.input.twist[2] == Approx(-0.0548872));
  CHECK(update.input.twist[3] == Approx(0.4));
  CHECK(update.input.twist[4] == 0.0);
  CHECK(update.input.twist[5] == 0.0);
  CHECK(update.input.deadman);
  CHECK_FALSE(update.lost);
  CHECK_FALSE(update.button);
}

TEST_CASE("SpaceMouse: the latest reading repeats at rate_hz while the cap is held", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  constexpr double kRate = 50.0;  // one update per 20 ms
  constexpr std::size_t kUpdates = 11;
  SpaceMouse mouse(config_for(fake, kRate), recorder.callback());
  const std::array<int, 6> reading{0, 0, 350, 0, 0, 0};
  REQUIRE(fake.send_motion(reading, 8) == 1);  // one event, then nothing
  REQUIRE(recorder.wait_for([&](const std::vector<Received>& all) {
    return static_cast<std::size_t>(std::count_if(all.begin(), all.end(), carrying(reading))) >= kUpdates;
  }));
  const auto all = recorder.all();
  const auto first = std::find_if(all.begin(), all.end(), carrying(reading));
  REQUIRE(static_cast<std::size_t>(all.end() - first) >= kUpdates);
  const std::vector<Received> held(first, first + static_cast<std::ptrdiff_t>(kUpdates));
  for (const Received& r : held) {
    CHECK(r.update.axes == reading);  // every update after the event carries it
    CHECK(r.update.input.twist[0] == Approx(0.1));
    CHECK(r.update.input.deadman);
    CHECK_FALSE(r.update.button);
  }
  // No faster than rate_hz: 10 repeats take at least ~10 periods (one of slack for the
  // callback's own timing).
  CHECK(held.back().at - held.front().at >= 9 * 20ms);
}

TEST_CASE("SpaceMouse: button presses and releases arrive as edges, in order", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  SpaceMouse mouse(config_for(fake), recorder.callback());
  REQUIRE(fake.send_button(3, true) == 1);
  REQUIRE(fake.send_button(3, false) == 1);
  REQUIRE(fake.send_button(0, true) == 1);
  REQUIRE(recorder.wait_for([](const std::vector<Received>& all) {
    return std::count_if(all.begin(), all.end(), [](const Received& r) { return r.update.button.has_value(); }) >= 3;
  }));
  std::vector<std::pair<int, bool>> edges;
  for (const Received& r : recorder.all()) {
    if (!r.update.button) continue;
    edges.push_back(*r.update.button);
    CHECK(r.update.input.deadman);
    CHECK(r.update.input.twist.isZero(0.0));
  }
  CHECK(edges == std::vector<std::pair<int, bool>>{{3, true}, {3, false}, {0, true}});
}

TEST_CASE("SpaceMouse: a removed device zeroes the reading, the stream goes on", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  SpaceMouse mouse(config_for(fake), recorder.callback());
  const std::array<int, 6> reading{0, 350, 0, 0, 0, 0};
  REQUIRE(fake.send_motion(reading, 8) == 1);
  REQUIRE(recorder.wait_for([&](const std::vector<Received>& all) { return any_with(all, reading); }));
  REQUIRE(fake.send_device(false) == 1);
  REQUIRE(recorder.wait_for([&](const std::vector<Received>& all) {
    const auto held = std::find_if(all.begin(), all.end(), carrying(reading));
    return std::count_if(held, all.end(), carrying({})) >= 2;  // zeroed, then repeated
  }));
  for (const Received& r : recorder.all()) {
    CHECK(r.update.input.deadman);
    CHECK_FALSE(r.update.lost);
  }
  CHECK(mouse.connected());
}

TEST_CASE("SpaceMouse: a daemon that hangs up gives one lost update and the stream ends", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  const std::array<int, 6> reading{0, 0, -350, 0, 0, 0};
  {
    SpaceMouse mouse(config_for(fake), recorder.callback());
    REQUIRE(fake.send_motion(reading, 8) == 1);
    REQUIRE(recorder.wait_for([&](const std::vector<Received>& all) { return any_with(all, reading); }));
    fake.close_clients();
    REQUIRE(recorder.wait_for([](const std::vector<Received>& all) { return !all.empty() && all.back().update.lost; }));
    CHECK_FALSE(mouse.connected());
    // The reader stopped: nothing more within 10 periods (100 ms).
    const std::size_t count = recorder.all().size();
    CHECK_FALSE(recorder.wait_for([&](const std::vector<Received>& all) { return all.size() > count; }, 100ms));
  }
  const auto all = recorder.all();
  REQUIRE(all.size() >= 2);
  CHECK(std::count_if(all.begin(), all.end(), [](const Received& r) { return r.update.lost; }) == 1);
  const SpaceMouseUpdate& lost = all.back().update;
  CHECK(lost.lost);
  CHECK_FALSE(lost.input.deadman);
  CHECK(lost.input.twist.isZero(0.0));  // though the cap was last held
  CHECK(lost.axes == std::array<int, 6>{});
  CHECK_THAT(lost.reason, Catch::Contains("spacenavd closed the connection"));
  CHECK(all[all.size() - 2].update.axes == reading);
  CHECK(all[all.size() - 2].update.input.twist[0] == Approx(-0.1));
  for (std::size_t i = 0; i + 1 < all.size(); ++i) CHECK(all[i].update.input.deadman);
}

TEST_CASE("SpaceMouse: no daemon at the path is a clear error naming it", "[teleop]") {
  aura::test::TempDir dir;
  SpaceMouseConfig config;
  config.socket = (dir.path() / "nobody.sock").string();
  const auto ignore = [](const SpaceMouseUpdate&) {};
  CHECK_THROWS_WITH(SpaceMouse(config, ignore),
                    Catch::Contains("SpaceMouse: cannot connect to spacenavd at " + config.socket + ": ") &&
                        Catch::Contains("No such file or directory") && Catch::Contains("is spacenavd running?") &&
                        Catch::Contains("SPNAV_SOCKET"));

  // A socket file nobody listens on: a daemon that died without removing it.
  config.socket = (dir.path() / "stale.sock").string();
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, config.socket.c_str(), sizeof addr.sun_path - 1);
  REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0);
  CHECK_THROWS_WITH(SpaceMouse(config, ignore),
                    Catch::Contains("spacenavd at " + config.socket + ": Connection refused"));
  ::close(fd);
}

TEST_CASE("SpaceMouse: one at a time (libspnav keeps one connection per process)", "[teleop]") {
  FakeSpacenavd fake;
  Recorder recorder;
  {
    SpaceMouse first(config_for(fake), recorder.callback());
    CHECK_THROWS_WITH(SpaceMouse(config_for(fake), recorder.callback()),
                      Catch::Contains("another SpaceMouse is open in this process"));
    // The first one is untouched.
    CHECK(first.connected());
    REQUIRE(fake.send_button(1, true) == 1);
    REQUIRE(recorder.wait_for([](const std::vector<Received>& all) {
      return std::any_of(all.begin(), all.end(), [](const Received& r) { return r.update.button.has_value(); });
    }));
  }
  // Once it is gone, a new one connects.
  SpaceMouse again(config_for(fake), recorder.callback());
  CHECK(again.connected());
  CHECK(again.protocol() == 1);
  CHECK(fake.wait_for([](const std::vector<FakeSpnavClient>& clients) {
    const auto ours = [](const FakeSpnavClient& c) { return c.name == kClientName; };
    return std::count_if(clients.begin(), clients.end(), ours) == 2;
  }));
}
