// The sim_poses monitor: object poses from a simulator (paper §4.3.2, where Isaac Sim
// streams them over ROS 2) as location and stacking evidence, and the object attributes
// it knows (a kettle's lid) as attribute evidence. They arrive as source events of type
// "object_poses" / "object_attributes" (the workspace twin, a recorded events.jsonl) and,
// when "listen" is set, as UDP datagrams of the same JSON from any simulator bridge. A
// person's 3D keypoints ("human_keypoints", human_keypoints.hpp) become
// extensions.human_keypoints for speed and separation monitoring.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>

#include "auraplug/sim_poses/human_keypoints.hpp"
#include "auraplug/sim_poses/pose_mapper.hpp"
#include "auraplug/support/json.hpp"

namespace aura::sim_poses {
namespace {

// A bound UDP socket with a receive timeout, closed on destruction.
class UdpSocket {
 public:
  explicit UdpSocket(const std::string& listen) {
    const auto colon = listen.rfind(':');
    const std::string host = listen.substr(0, colon);
    const int port = std::stoi(listen.substr(colon + 1));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (port <= 0 || port > 65535 || inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1)
      throw sdk::Error(AURA_INVALID_ARGUMENT, "sim_poses: /listen: \"" + listen + "\" is not IPv4-ADDRESS:PORT");
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("sim_poses: socket: ") + std::strerror(errno));
    timeval timeout{0, 100000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("sim_poses: cannot listen on udp " + listen + ": " + why);
    }
  }
  ~UdpSocket() { ::close(fd_); }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // One datagram, or an empty string after the timeout.
  std::string receive() {
    std::string buffer(65536, '\0');
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
    if (n <= 0) return {};
    buffer.resize(static_cast<std::size_t>(n));
    return buffer;
  }

 private:
  int fd_ = -1;
};

}  // namespace

class SimPosesMonitor final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "sim_poses";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Object poses and attributes streamed by a simulator (source events or UDP JSON) as object locations, "
      "stacking and attributes";
  static constexpr const char* kConfigSchema = aura::sim_poses::kConfigSchema;

  SimPosesMonitor(sdk::Host host, std::string_view config_json)
      : Monitor(host), mapper_(load(host, config_json, listen_)) {
    if (!listen_.empty()) socket_ = std::make_unique<UdpSocket>(listen_);
  }

  void start() override {
    if (!socket_) return;
    running_ = true;
    listener_ = std::thread([this] {
      while (running_) {
        const std::string datagram = socket_->receive();
        if (!datagram.empty()) fold(datagram, "datagram");
      }
    });
  }

  void stop() override {
    running_ = false;
    if (listener_.joinable()) listener_.join();
  }

  ~SimPosesMonitor() override { stop(); }

  void on_frame(const sdk::Frame&) override {}

  void on_event(std::string_view event_json) override {
    const nlohmann::json event = nlohmann::json::parse(event_json, nullptr, false);
    if (!event.is_object()) return;
    const std::string type = event.value("type", std::string());
    if (type == "object_poses" || type == "object_attributes" || type == "human_keypoints") fold(event_json, "event");
  }

 private:
  static PoseMapper load(const sdk::Host& host, std::string_view config_json, std::string& listen) {
    try {
      Config config = parse_config(support::parse_or_throw(config_json, kName, "config"),
                                   support::parse_or_throw(host.read_task(), kName, "the task"));
      listen = config.listen;
      return PoseMapper(std::move(config));
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
    }
  }

  // A malformed message is logged and dropped: one bad datagram must not stop the stream.
  void fold(std::string_view text, const char* kind) {
    std::optional<nlohmann::json> patch;
    try {
      const nlohmann::json message = support::parse_or_throw(text, kName, kind);
      std::lock_guard lock(mutex_);
      if (message.value("type", std::string()) == "human_keypoints") patch = human_keypoints_patch(message, kind);
      else patch = mapper_.update(message);
    } catch (const std::exception& e) {
      host().warn(std::string("sim_poses: dropped a ") + kind + ": " + e.what());
      return;
    }
    if (patch && host().emit_evidence(patch->dump()) != AURA_OK) host().warn("sim_poses: the host refused the evidence");
  }

  std::string listen_;
  std::mutex mutex_;
  PoseMapper mapper_;
  std::unique_ptr<UdpSocket> socket_;
  std::atomic<bool> running_{false};
  std::thread listener_;
};

}  // namespace aura::sim_poses

AURA_PLUGIN(aura::sim_poses::SimPosesMonitor)
