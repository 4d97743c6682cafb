// runner_process.hpp (private to aura_plugin) -- one aura-plugin-runner process, seen from
// the host: its channels, its frame memory and the thread that serves its host-service
// requests with the instance's own aura_host_api table.
// OWNERSHIP: the RunnerProcess owns the process: its destructor closes the command
// channel (the runner exits), reaps it (killing it after a grace period), stops the
// service thread and unmaps the frame memory.
// THREAD: call()/write_frame()/kill() from one thread at a time (the instance's calls are
// serialized); the service thread is internal.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <aura/plugin.h>

#include "aura/plugin/isolation_protocol.hpp"

namespace aura::plugin {

struct RunnerLaunch {
  std::filesystem::path runner;  // the executable
  std::filesystem::path plugin;  // the .so
  std::string plugin_name;
  std::string instance;
};

// "was killed by signal 11 (SIGSEGV: Segmentation fault)" / "exited with status 3".
std::string describe_wait_status(int status);

class RunnerProcess {
 public:
  // Starts the runner and reads its Hello within `startup`. `host`/`ctx` may be NULL (a
  // runner that only describes the plugin: its service requests are refused). On failure
  // returns nullptr and says why in `error`; `hello` gets the Hello message either way
  // when one came.
  static std::unique_ptr<RunnerProcess> start(const RunnerLaunch& launch, const aura_host_api* host,
                                              aura_host_context* ctx, std::chrono::milliseconds startup,
                                              wire::Message& hello, std::string& error);
  ~RunnerProcess();
  RunnerProcess(const RunnerProcess&) = delete;
  RunnerProcess& operator=(const RunnerProcess&) = delete;

  std::int64_t pid() const { return pid_; }

  enum class Outcome { answered, died, timed_out, protocol_error };
  // Sends a command and waits for its result until `deadline`. On died the wait status
  // is in `*status`; on timed_out the caller decides (kill()).
  Outcome call(wire::Op op, std::int64_t a, const std::string& body, std::chrono::steady_clock::time_point deadline,
               wire::Message& result, int* status);

  // Copies `bytes` of pixels to the frame memory (grown as needed); false on failure.
  bool write_frame(const std::uint8_t* data, std::size_t bytes);

  // SIGKILL and reap; the wait status.
  int kill();
  // The runner's resident set size in bytes (0 when unknown).
  std::uint64_t resident_bytes() const;

 private:
  RunnerProcess() = default;
  int reap(std::chrono::milliseconds grace);
  void serve(const aura_host_api* host, aura_host_context* ctx);

  std::int64_t pid_ = 0;
  std::optional<int> wait_status_;
  int command_fd_ = -1;
  int service_fd_ = -1;
  int frame_fd_ = -1;
  void* frame_map_ = nullptr;
  std::size_t frame_capacity_ = 0;
  std::thread service_;
};

}  // namespace aura::plugin
