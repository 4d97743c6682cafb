// A real Mosquitto broker for one test (Debian `mosquitto`), on a free loopback port.
//
// The generated config refuses anonymous clients (allow_anonymous false), takes its users
// from a password file made with `mosquitto_passwd -b`, and its rights from an ACL file
// ("user <name>" then "topic read|write|readwrite <pattern>" lines). start() forks the
// broker and waits until it accepts connections; kill() ends it with SIGKILL (a crash as
// the clients see it); start() again brings it back on the same port. The destructor
// kills it. Throws std::runtime_error when the broker or mosquitto_passwd cannot run.
// With a BrokerTls it also listens on tls_port() (a second loopback port) for TLS with
// the given CA, certificate and key (tests/support/test_certs.hpp makes them), optionally
// demanding a client certificate signed by that CA (require_certificate true); the users,
// passwords and ACL are the same on both listeners.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "temp_dir.hpp"

namespace aura::test {

struct BrokerUser {
  std::string name;
  std::string password;
  std::vector<std::string> acl;  // e.g. "readwrite aura/cell_a/#", "write aura/+/evidence/hr"
};

struct BrokerTls {
  std::filesystem::path ca_file;
  std::filesystem::path cert_file;
  std::filesystem::path key_file;
  bool require_certificate = false;
};

class MosquittoBroker {
 public:
  // `extra_config`: more mosquitto.conf lines (e.g. "max_queued_messages 0\n").
  explicit MosquittoBroker(std::vector<BrokerUser> users, std::string extra_config = "",
                           std::optional<BrokerTls> tls = std::nullopt)
      : users_(std::move(users)),
        extra_config_(std::move(extra_config)),
        tls_(std::move(tls)),
        port_(free_port()),
        tls_port_(tls_ ? free_port() : -1) {
    write_files();
    start();
  }
  ~MosquittoBroker() { kill(); }
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  int port() const { return port_; }
  int tls_port() const { return tls_port_; }  // -1 without a BrokerTls
  const std::filesystem::path& dir() const { return dir_.path(); }
  std::filesystem::path log_file() const { return dir_.path() / "mosquitto.log"; }
  bool running() const { return pid_ > 0; }

  void start() {
    if (pid_ > 0) return;
    const std::string conf = (dir_.path() / "mosquitto.conf").string();
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork for mosquitto failed");
    if (pid_ == 0) {
      const int out = ::open((dir_.path() / "mosquitto.stderr").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (out >= 0) {
        ::dup2(out, 1);
        ::dup2(out, 2);
      }
      ::execlp("mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
      ::execl("/usr/sbin/mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));  // not on PATH
      ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!accepts(port_) || (tls_ && !accepts(tls_port_))) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("mosquitto exited at start (status " + std::to_string(status) + "); see " +
                                 log_file().string());
      }
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("mosquitto did not listen on port " + std::to_string(port_) +
                                 (tls_ ? " and " + std::to_string(tls_port_) : ""));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    socklen_t len = sizeof addr;
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
      throw std::runtime_error("no free loopback port");
    ::close(fd);
    return ntohs(addr.sin_port);
  }

  static bool accepts(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    ::close(fd);
    return ok;
  }

  void write_files() {
    const auto passwd = dir_.path() / "passwd";
    const auto acl = dir_.path() / "acl";
    std::ofstream(passwd).close();
    std::ofstream acl_out(acl);
    for (const BrokerUser& u : users_) {
      const std::string cmd = "mosquitto_passwd -b '" + passwd.string() + "' '" + u.name + "' '" + u.password + "'";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("failed: " + cmd);
      acl_out << "user " << u.name << "\n";
      for (const std::string& rule : u.acl) acl_out << "topic " << rule << "\n";
      acl_out << "\n";
    }
    acl_out.close();
    std::ofstream conf(dir_.path() / "mosquitto.conf");
    conf << "listener " << port_ << " 127.0.0.1\n"
         << "allow_anonymous false\n"
         << "password_file " << passwd.string() << "\n"
         << "acl_file " << acl.string() << "\n"
         << "persistence false\n"
         << "log_dest file " << log_file().string() << "\n"
         << "log_type error\nlog_type warning\nlog_type notice\nlog_type information\n";
    // As root the broker would drop to the user "mosquitto", who cannot read these files.
    if (::getuid() == 0) conf << "user root\n";
    conf << extra_config_;
    if (!tls_) return;
    // Last, so that the lines above (and extra_config's) stay the plain listener's.
    conf << (extra_config_.empty() || extra_config_.back() == '\n' ? "" : "\n")
         << "listener " << tls_port_ << " 127.0.0.1\n"
         << "cafile " << tls_->ca_file.string() << "\n"
         << "certfile " << tls_->cert_file.string() << "\n"
         << "keyfile " << tls_->key_file.string() << "\n"
         << "require_certificate " << (tls_->require_certificate ? "true" : "false") << "\n";
  }

  TempDir dir_;
  std::vector<BrokerUser> users_;
  std::string extra_config_;
  std::optional<BrokerTls> tls_;
  int port_;
  int tls_port_;
  pid_t pid_ = -1;
};

}  // namespace aura::test
