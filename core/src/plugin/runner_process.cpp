// One aura-plugin-runner process seen from the host (see runner_process.hpp).
#include "runner_process.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

extern char** environ;

namespace aura::plugin {
namespace {

aura_string_view view(const std::string& s) { return aura_string_view{s.data(), s.size()}; }

void copy_into(void* user, aura_string_view text) {
  *static_cast<std::string*>(user) = text.data ? std::string(text.data, text.size) : std::string();
}

// A descriptor numbered 6 or more (so that the dup2s to 3, 4, 5 never overwrite one
// another), close-on-exec; the original is closed.
int high_fd(int fd) {
  if (fd < 0) return fd;
  const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 6);
  ::close(fd);
  return moved;
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

std::string describe_wait_status(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* abbrev = ::sigabbrev_np(sig);
    const char* text = ::strsignal(sig);
    return "was killed by signal " + std::to_string(sig) + " (" + (abbrev ? std::string("SIG") + abbrev : "?") +
           ": " + (text ? text : "unknown") + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended (wait status " + std::to_string(status) + ")";
}

std::unique_ptr<RunnerProcess> RunnerProcess::start(const RunnerLaunch& launch, const aura_host_api* host,
                                                    aura_host_context* ctx, std::chrono::milliseconds startup,
                                                    wire::Message& hello, std::string& error) {
  int command[2], service[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, command) != 0) {
    error = std::string("socketpair: ") + std::strerror(errno);
    return nullptr;
  }
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, service) != 0) {
    error = std::string("socketpair: ") + std::strerror(errno);
    ::close(command[0]);
    ::close(command[1]);
    return nullptr;
  }
  std::unique_ptr<RunnerProcess> p(new RunnerProcess());
  p->command_fd_ = command[0];
  p->service_fd_ = service[0];
  p->frame_fd_ = ::memfd_create("aura-frames", MFD_CLOEXEC);
  int child_command = high_fd(command[1]);
  int child_service = high_fd(service[1]);
  int child_frames = p->frame_fd_ < 0 ? -1 : ::fcntl(p->frame_fd_, F_DUPFD_CLOEXEC, 6);
  if (p->frame_fd_ < 0 || child_command < 0 || child_service < 0 || child_frames < 0) {
    error = std::string("file descriptors for the runner: ") + std::strerror(errno);
    close_fd(child_command);
    close_fd(child_service);
    close_fd(child_frames);
    return nullptr;
  }
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_adddup2(&actions, child_command, wire::kCommandFd);
  ::posix_spawn_file_actions_adddup2(&actions, child_service, wire::kServiceFd);
  ::posix_spawn_file_actions_adddup2(&actions, child_frames, wire::kFrameFd);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 34))
  ::posix_spawn_file_actions_addclosefrom_np(&actions, wire::kFrameFd + 1);
#endif
  const std::string exe = launch.runner.string(), plugin = launch.plugin.string();
  std::vector<std::string> args{exe, "--plugin", plugin, "--name", launch.plugin_name, "--instance", launch.instance};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  ::posix_spawn_file_actions_destroy(&actions);
  close_fd(child_command);
  close_fd(child_service);
  close_fd(child_frames);
  if (rc != 0) {
    error = "cannot start " + exe + ": " + std::strerror(rc);
    return nullptr;
  }
  p->pid_ = pid;
  p->service_ = std::thread([raw = p.get(), host, ctx] { raw->serve(host, ctx); });
  const auto r = wire::receive(p->command_fd_, hello, std::chrono::steady_clock::now() + startup);
  if (r != wire::ReadResult::ok || hello.op != wire::Op::hello) {
    const int status = r == wire::ReadResult::closed ? p->reap(std::chrono::milliseconds(500)) : p->kill();
    error = "the runner " + exe + " (pid " + std::to_string(pid) + ") " +
            (r == wire::ReadResult::timeout ? "did not answer within " + std::to_string(startup.count()) + " ms"
                                            : describe_wait_status(status)) +
            " before it described the plugin";
    return nullptr;
  }
  return p;
}

RunnerProcess::~RunnerProcess() {
  close_fd(command_fd_);  // the runner sees the end of its commands and exits
  if (pid_ > 0) reap(std::chrono::milliseconds(1000));
  if (service_fd_ >= 0) ::shutdown(service_fd_, SHUT_RDWR);
  if (service_.joinable()) service_.join();
  close_fd(service_fd_);
  if (frame_map_) ::munmap(frame_map_, frame_capacity_);
  close_fd(frame_fd_);
}

int RunnerProcess::reap(std::chrono::milliseconds grace) {
  if (wait_status_) return *wait_status_;
  const auto until = std::chrono::steady_clock::now() + grace;
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(static_cast<pid_t>(pid_), &status, WNOHANG);
    if (r == static_cast<pid_t>(pid_)) break;
    if (r < 0 && errno != EINTR) {
      status = 0;
      break;
    }
    if (std::chrono::steady_clock::now() >= until) return kill();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  wait_status_ = status;
  return status;
}

int RunnerProcess::kill() {
  if (wait_status_) return *wait_status_;
  ::kill(static_cast<pid_t>(pid_), SIGKILL);
  int status = 0;
  while (::waitpid(static_cast<pid_t>(pid_), &status, 0) < 0 && errno == EINTR) {
  }
  wait_status_ = status;
  return status;
}

RunnerProcess::Outcome RunnerProcess::call(wire::Op op, std::int64_t a, const std::string& body,
                                           std::chrono::steady_clock::time_point deadline, wire::Message& result,
                                           int* status) {
  if (wait_status_ || !wire::send(command_fd_, op, a, 0, body)) {
    if (status) *status = reap(std::chrono::milliseconds(500));
    return Outcome::died;
  }
  switch (wire::receive(command_fd_, result, deadline)) {
    case wire::ReadResult::ok:
      return result.op == wire::Op::result ? Outcome::answered : Outcome::protocol_error;
    case wire::ReadResult::timeout:
      return Outcome::timed_out;
    case wire::ReadResult::closed:
    case wire::ReadResult::error:
      break;
  }
  if (status) *status = reap(std::chrono::milliseconds(500));
  return Outcome::died;
}

bool RunnerProcess::write_frame(const std::uint8_t* data, std::size_t bytes) {
  if (bytes > frame_capacity_) {
    const std::size_t capacity = (bytes + (1u << 20) - 1) & ~static_cast<std::size_t>((1u << 20) - 1);
    if (frame_map_) ::munmap(frame_map_, frame_capacity_);
    frame_map_ = nullptr;
    frame_capacity_ = 0;
    if (::ftruncate(frame_fd_, static_cast<off_t>(capacity)) != 0) return false;
    void* map = ::mmap(nullptr, capacity, PROT_READ | PROT_WRITE, MAP_SHARED, frame_fd_, 0);
    if (map == MAP_FAILED) return false;
    frame_map_ = map;
    frame_capacity_ = capacity;
  }
  if (bytes > 0 && data) std::memcpy(frame_map_, data, bytes);
  return true;
}

std::uint64_t RunnerProcess::resident_bytes() const {
  std::ifstream statm("/proc/" + std::to_string(pid_) + "/statm");
  std::uint64_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

// Serves the runner's host-service requests with the instance's host table, until the
// runner's end of the channel closes.
void RunnerProcess::serve(const aura_host_api* host, aura_host_context* ctx) {
  using wire::Op;
  wire::Message m;
  while (wire::receive(service_fd_, m) == wire::ReadResult::ok) {
    std::string text;
    aura_status status = AURA_NOT_SUPPORTED;
    if (!host) {  // a describing runner: nothing to serve
      if (m.op != Op::log && m.op != Op::run_finished) wire::send(service_fd_, m.op, AURA_NOT_SUPPORTED, 0, {});
      continue;
    }
    switch (m.op) {
      case Op::log:
        host->log(ctx, static_cast<aura_log_level>(m.a), view(m.body));
        continue;
      case Op::run_finished:
        host->run_finished(ctx, static_cast<std::uint64_t>(m.a), static_cast<aura_run_state>(m.b), view(m.body));
        continue;
      case Op::now_ns:
        wire::send(service_fd_, m.op, host->now_ns(ctx), 0, {});
        continue;
      case Op::emit_evidence:
        status = host->emit_evidence(ctx, view(m.body));
        break;
      case Op::read_world:
        status = host->read_world(ctx, copy_into, &text);
        break;
      case Op::read_task:
        status = host->read_task(ctx, copy_into, &text);
        break;
      case Op::read_run:
        if (AURA_HAS_FIELD(host, aura_host_api, read_run) && host->read_run)
          status = host->read_run(ctx, copy_into, &text);
        break;
      case Op::model_chat:
        status = host->model_chat(ctx, view(m.body), copy_into, &text);
        break;
      default:
        spdlog::error("plugin runner (pid {}) sent an unknown service request {}; its service channel is closed",
                      pid_, static_cast<std::uint32_t>(m.op));
        return;
    }
    if (!wire::send(service_fd_, m.op, status, 0, text)) return;
  }
}

}  // namespace aura::plugin
