// A program the test starts as a child process, its stdout and stderr in files, stdin
// /dev/null; wait_exit() reaps it within a deadline (SIGKILL past it). For the tests that run
// aura-host and aura-eval as a user does.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace aura::test {

struct ChildProcess {
  pid_t pid = -1;
  std::filesystem::path out, err;  // <log_stem>.out, <log_stem>.err
};

inline ChildProcess start_process(const std::string& exe, const std::vector<std::string>& args,
                                  const std::filesystem::path& log_stem) {
  ChildProcess p;
  p.out = log_stem.string() + ".out";
  p.err = log_stem.string() + ".err";
  p.pid = ::fork();
  if (p.pid != 0) return p;
  const int out = ::open(p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = ::open(p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int in = ::open("/dev/null", O_RDONLY);
  ::dup2(out, 1);
  ::dup2(err, 2);
  ::dup2(in, 0);
  std::vector<char*> argv{const_cast<char*>(exe.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  ::_exit(127);
}

// The exit code, -signal when a signal ended it, -1000 when it was killed at the deadline.
inline int wait_exit(const ChildProcess& p, double timeout_s) {
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (::waitpid(p.pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(p.pid, SIGKILL);
      ::waitpid(p.pid, &status, 0);
      return -1000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

inline std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace aura::test
