// A fake spacenavd for one test: the daemon's side of the UNIX-socket protocol that
// libspnav 1.0 speaks (spacenavd 1.1's proto_unix.c), on <temp dir>/spnav.sock, served by
// its own thread, with one fake SpaceNavigator attached.
//
// The protocol, all int32 in host byte order: a new client is at protocol 0 and may send
// REQ_TAG | REQ_CHANGE_PROTO | v (0x7faa5500 | v); the daemon answers the same word with
// min(v, 1) and from then on reads 32-byte requests {type, data[7]}, dispatched on
// type & 0xffff, answering with the request echoed and data[6] = status (0 done, -1
// refused). SET_NAME gets no answer: its string comes in 24-byte chunks, data[6] the bytes
// left (0x10000 set on continuation chunks); string answers (DEV_NAME, DEV_PATH) are framed
// the same way. Any other 4-byte word from a protocol-0 client is a float sensitivity.
// Events are 8 words: {0, x, y, z, rx, ry, rz, period ms} motion (times the client's
// sensitivity), {1 press | 2 release, button, pressed}, {3, 0 added | 1 removed, id,
// device type, USB vendor, product}, each only to clients whose event mask has it (protocol
// 1 default: motion, button, device; protocol 0: motion, button). Served: the per-client
// requests (name, sensitivity, event mask) and the device queries; the configuration
// requests (0x3000..) are refused with -1.
//
// close_clients() hangs up on every client (a daemon that dies), stop() also closes the
// listening socket. THREAD: every member may be called from the test thread while the
// daemon's thread serves; send_* return how many clients the event went to.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "temp_dir.hpp"

namespace aura::test {

// What the fake knows of one client connection, in the order they connected.
struct FakeSpnavClient {
  int requested_protocol = -1;  // the version the client asked for; -1: it never asked
  int protocol = 0;             // the version served
  std::string name;             // from SET_NAME
  std::uint32_t evmask = 0x03;  // motion | button until the client switches or sets it
  float sensitivity = 1.0f;
  std::vector<std::int32_t> requests;  // v1 request types as sent (REQ_TAG included if set)
  bool connected = true;
};

class FakeSpacenavd {
 public:
  static constexpr std::int32_t kReqTag = 0x7faa0000;
  static constexpr std::int32_t kChangeProto = 0x5500;
  static constexpr std::uint32_t kEvmaskMotion = 0x01, kEvmaskButton = 0x02, kEvmaskDev = 0x04;
  static constexpr const char* kDeviceName = "3Dconnexion SpaceNavigator (fake)";

  FakeSpacenavd() : socket_path_(dir_.path() / "spnav.sock") {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    const std::string path = socket_path_.string();
    if (path.size() >= sizeof addr.sun_path) throw std::runtime_error("fake spacenavd: socket path too long: " + path);
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0 || ::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_fd_, 8) != 0 || ::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0)
      throw std::runtime_error("fake spacenavd: cannot listen on " + path + ": " + std::strerror(errno));
    thread_ = std::thread([this] { serve(); });
  }
  ~FakeSpacenavd() { stop(); }
  FakeSpacenavd(const FakeSpacenavd&) = delete;
  FakeSpacenavd& operator=(const FakeSpacenavd&) = delete;

  std::string socket_path() const { return socket_path_.string(); }

  std::vector<FakeSpnavClient> clients() const {
    std::lock_guard lock(mutex_);
    return clients_;
  }
  // Waits up to `timeout` until `ready(clients)` holds; returns whether it did.
  bool wait_for(const std::function<bool(const std::vector<FakeSpnavClient>&)>& ready,
                std::chrono::milliseconds timeout = std::chrono::seconds(5)) const {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return ready(clients_); });
  }

  int send_motion(const std::array<int, 6>& axes, int period_ms) {
    std::lock_guard lock(mutex_);
    int sent = 0;
    for (Connection& c : connections_) {
      const FakeSpnavClient& client = clients_[c.client];
      if ((client.evmask & kEvmaskMotion) == 0) continue;
      Packet event{0, 0, 0, 0, 0, 0, 0, period_ms};
      for (std::size_t i = 0; i < 6; ++i)
        event[i + 1] = static_cast<std::int32_t>(static_cast<float>(axes[i]) * client.sensitivity);
      sent += write_packet(c.fd, event) ? 1 : 0;
    }
    return sent;
  }
  int send_button(int number, bool pressed) {
    return broadcast(kEvmaskButton, Packet{pressed ? 1 : 2, number, pressed ? 1 : 0, 0, 0, 0, 0, 0});
  }
  // A device plugged in (added) or pulled out: {3, op, id 0, DEV_SNAV, 046d:c626}.
  int send_device(bool added) {
    return broadcast(kEvmaskDev, Packet{3, added ? 0 : 1, 0, kDevType, kUsbVendor, kUsbProduct, 0, 0});
  }

  // Hangs up on every client; returns once they are closed.
  void close_clients() {
    std::unique_lock lock(mutex_);
    close_requested_ = true;
    wake();
    changed_.wait(lock, [&] { return !close_requested_ || stopped_; });
  }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      if (stopped_) return;
      stopped_ = true;
      wake();
    }
    thread_.join();
    for (const Connection& c : connections_) ::close(c.fd);
    ::close(listen_fd_);
    ::close(wake_[0]);
    ::close(wake_[1]);
    std::error_code ec;
    std::filesystem::remove(socket_path_, ec);
  }

 private:
  using Packet = std::array<std::int32_t, 8>;
  static constexpr std::int32_t kDevType = 0x206;  // DEV_SNAV, the Space Navigator
  static constexpr std::int32_t kUsbVendor = 0x046d, kUsbProduct = 0xc626;

  struct Connection {
    int fd = -1;
    std::size_t client = 0;  // index into clients_
    std::string input;       // bytes not yet a whole word or request
    std::string text;        // a SET_NAME string being received
    std::size_t text_length = 0;
  };

  void wake() { [[maybe_unused]] const ssize_t n = ::write(wake_[1], "x", 1); }

  static bool write_packet(int fd, const Packet& p) {
    return ::send(fd, p.data(), sizeof p, MSG_NOSIGNAL | MSG_DONTWAIT) == static_cast<ssize_t>(sizeof p);
  }

  int broadcast(std::uint32_t mask, const Packet& event) {
    std::lock_guard lock(mutex_);
    int sent = 0;
    for (const Connection& c : connections_)
      if ((clients_[c.client].evmask & mask) != 0) sent += write_packet(c.fd, event) ? 1 : 0;
    return sent;
  }

  void close_connection(std::size_t index) {
    ::close(connections_[index].fd);
    clients_[connections_[index].client].connected = false;
    connections_.erase(connections_.begin() + static_cast<std::ptrdiff_t>(index));
  }

  void serve() {
    std::vector<pollfd> watched;
    while (true) {
      {
        std::lock_guard lock(mutex_);
        if (stopped_) return;
        if (close_requested_) {
          while (!connections_.empty()) close_connection(0);
          close_requested_ = false;
          changed_.notify_all();
        }
        watched = {{wake_[0], POLLIN, 0}, {listen_fd_, POLLIN, 0}};
        for (const Connection& c : connections_) watched.push_back({c.fd, POLLIN, 0});
      }
      if (::poll(watched.data(), watched.size(), 1000) <= 0) continue;
      char drained[64];
      while (::read(wake_[0], drained, sizeof drained) > 0) {
      }
      std::lock_guard lock(mutex_);
      if ((watched[1].revents & POLLIN) != 0) accept_client();
      for (std::size_t w = 2; w < watched.size(); ++w) {
        if (watched[w].revents == 0) continue;
        for (std::size_t i = 0; i < connections_.size(); ++i)
          if (connections_[i].fd == watched[w].fd) {
            if (!receive(connections_[i])) close_connection(i);
            break;
          }
      }
      changed_.notify_all();
    }
  }

  void accept_client() {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    connections_.push_back(Connection{fd, clients_.size(), {}, {}, 0});
    clients_.emplace_back();
  }

  // Reads what the client sent and handles every whole word/request; false: hang up.
  bool receive(Connection& c) {
    char bytes[512];
    const ssize_t n = ::read(c.fd, bytes, sizeof bytes);
    if (n <= 0) return n < 0 && (errno == EAGAIN || errno == EINTR);
    c.input.append(bytes, static_cast<std::size_t>(n));
    while (true) {
      FakeSpnavClient& client = clients_[c.client];
      const std::size_t need = client.protocol == 0 ? sizeof(std::int32_t) : sizeof(Packet);
      if (c.input.size() < need) return true;
      if (client.protocol == 0) {
        std::int32_t word = 0;
        std::memcpy(&word, c.input.data(), sizeof word);
        change_protocol(c, client, word);
      } else {
        Packet request{};
        std::memcpy(request.data(), c.input.data(), sizeof request);
        handle(c, client, request);
      }
      c.input.erase(0, need);
    }
  }

  void change_protocol(const Connection& c, FakeSpnavClient& client, std::int32_t word) {
    if ((word & ~0xff) != (kReqTag | kChangeProto)) {
      const float sensitivity = std::bit_cast<float>(word);
      if (std::isfinite(sensitivity)) client.sensitivity = sensitivity;
      return;
    }
    client.requested_protocol = word & 0xff;
    client.protocol = std::min(client.requested_protocol, 1);
    const std::int32_t answer = kReqTag | kChangeProto | client.protocol;
    [[maybe_unused]] const ssize_t n = ::send(c.fd, &answer, sizeof answer, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (client.protocol > 0) client.evmask = kEvmaskMotion | kEvmaskButton | kEvmaskDev;
  }

  static void respond(const Connection& c, Packet response, std::int32_t status) {
    response[7] = status;
    write_packet(c.fd, response);
  }

  static void respond_text(const Connection& c, std::int32_t type, const std::string& text) {
    std::size_t at = 0;
    do {
      Packet chunk{type, 0, 0, 0, 0, 0, 0, 0};
      const std::size_t left = text.size() - at;
      std::memcpy(&chunk[1], text.data() + at, std::min<std::size_t>(left, 24));
      chunk[7] = static_cast<std::int32_t>(left) | (at == 0 ? 0 : 0x10000);
      write_packet(c.fd, chunk);
      at += 24;
    } while (at < text.size());
  }

  void receive_name(Connection& c, FakeSpnavClient& client, const Packet& request) {
    const std::size_t left = static_cast<std::size_t>(request[7] & 0xffff);
    if ((request[7] & 0x10000) == 0) {
      c.text.clear();
      c.text_length = left;
    }
    if (request[7] < 0 || left != c.text_length - c.text.size()) return;  // out of sequence
    c.text.append(reinterpret_cast<const char*>(&request[1]), std::min<std::size_t>(left, 24));
    if (c.text.size() == c.text_length) client.name = c.text;
  }

  void handle(Connection& c, FakeSpnavClient& client, Packet request) {
    client.requests.push_back(request[0]);
    switch (request[0] & 0xffff) {
      case 0x1000:  // SET_NAME
        receive_name(c, client, request);
        return;
      case 0x1001: {  // SET_SENS
        const float sensitivity = std::bit_cast<float>(request[1]);
        if (std::isfinite(sensitivity)) client.sensitivity = sensitivity;
        respond(c, request, std::isfinite(sensitivity) ? 0 : -1);
        return;
      }
      case 0x1002:  // GET_SENS
        request[1] = std::bit_cast<std::int32_t>(client.sensitivity);
        break;
      case 0x1003:  // SET_EVMASK
        client.evmask = static_cast<std::uint32_t>(request[1]);
        break;
      case 0x1004:  // GET_EVMASK
        request[1] = static_cast<std::int32_t>(client.evmask);
        break;
      case 0x2000:  // DEV_NAME
        respond_text(c, request[0], kDeviceName);
        return;
      case 0x2001:  // DEV_PATH
        respond_text(c, request[0], "/dev/input/fake-spacenav");
        return;
      case 0x2002:  // DEV_NAXES
        request[1] = 6;
        break;
      case 0x2003:  // DEV_NBUTTONS
        request[1] = 2;
        break;
      case 0x2004:  // DEV_USBID
        request[1] = kUsbVendor;
        request[2] = kUsbProduct;
        break;
      case 0x2005:  // DEV_TYPE
        request[1] = kDevType;
        break;
      default:
        respond(c, request, -1);
        return;
    }
    respond(c, request, 0);
  }

  TempDir dir_;
  std::filesystem::path socket_path_;
  int listen_fd_ = -1;
  int wake_[2] = {-1, -1};
  std::thread thread_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::vector<Connection> connections_;
  std::vector<FakeSpnavClient> clients_;
  bool close_requested_ = false;
  bool stopped_ = false;
};

}  // namespace aura::test
