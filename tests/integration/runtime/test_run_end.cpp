// How aura-host ends: an interrupted run exits 128 + the signal (130 SIGINT, 143 SIGTERM)
// with stopped_by "signal" and its outputs finalized; a closed stdout (`aura-host | head`)
// does not kill the run with SIGPIPE before summary.json is written; a SIGKILL leaves a
// readable summary.json ("final": false) and whole JSONL lines; a run the twin's robot ends
// by refusing a program still finalizes every output.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kTask = std::string(AURA_SOURCE_DIR) + "/tasks/hand_layup";

// Starts aura-host with `args` on the twin, stdout to `stdout_fd` (stderr to /dev/null).
pid_t start_host(const std::vector<std::string>& args, int stdout_fd) {
  const pid_t child = ::fork();
  if (child != 0) return child;
  ::dup2(stdout_fd, 1);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  ::dup2(null_fd, 2);
  std::vector<char*> argv{const_cast<char*>(AURA_HOST_EXE)};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(AURA_HOST_EXE, argv.data());
  ::_exit(127);
}

int wait_exit(pid_t child, double timeout_s) {
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (::waitpid(child, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

}  // namespace

TEST_CASE("SIGINT and SIGTERM end a live run with 130 / 143 and stopped_by signal") {
  for (const int signal : {SIGINT, SIGTERM}) {
    aura::test::TempDir dir;
    const fs::path out = dir.path() / "out";
    const int null_fd = ::open("/dev/null", O_WRONLY);
    const pid_t child = start_host({"--task", kTask, "--source", "twin", "--live", "--out", out.string()}, null_fd);
    ::close(null_fd);
    REQUIRE(child > 0);
    const fs::path decisions = out / "decisions.jsonl";
    for (int i = 0; i < 3000 && !(fs::exists(decisions) && fs::file_size(decisions) > 0); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    REQUIRE(fs::exists(decisions));
    ::kill(child, signal);
    CHECK(wait_exit(child, 20.0) == 128 + signal);
    const json summary = read_json(out / "summary.json");
    CHECK(summary["stopped_by"] == "signal");
    CHECK(summary["final"] == true);
  }
}

TEST_CASE("SIGKILL mid-run leaves a readable summary.json and whole JSONL lines") {
  aura::test::TempDir dir;
  const fs::path out = dir.path() / "out";
  const int null_fd = ::open("/dev/null", O_WRONLY);
  const pid_t child = start_host({"--task", kTask, "--source", "twin", "--live", "--out", out.string()}, null_fd);
  ::close(null_fd);
  REQUIRE(child > 0);
  // The first checkpoint comes with the first cycle; wait for a decision too, then a
  // little longer so more than one checkpoint was written.
  const fs::path decisions = out / "decisions.jsonl";
  for (int i = 0; i < 3000 && !(fs::exists(out / "summary.json") && fs::exists(decisions) && fs::file_size(decisions) > 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(child, SIGKILL);
  CHECK(wait_exit(child, 20.0) == -SIGKILL);
  REQUIRE(fs::exists(out / "summary.json"));
  const json summary = read_json(out / "summary.json");
  CHECK(summary["final"] == false);
  CHECK(summary["stopped_by"].is_null());
  CHECK(summary["cycles"].get<long>() >= 1);
  CHECK(summary["task"] == "hand_layup");
  CHECK(summary.contains("evidence"));
  for (const char* file : {"decisions.jsonl", "evidence.jsonl", "snapshots.jsonl"}) {
    INFO(file);
    std::ifstream in(out / file);
    std::size_t lines = 0;
    for (std::string line; std::getline(in, line); ++lines) CHECK_NOTHROW(json::parse(line));
    CHECK(lines > 0);
  }
}

TEST_CASE("a run the twin's robot ends by refusing a program still writes summary.json") {
  aura::test::TempDir dir;
  const fs::path task = dir.path() / "task";
  fs::copy(kTask, task, fs::copy_options::recursive);
  for (const auto& entry : fs::directory_iterator(task / "programs"))
    std::ofstream(entry.path(), std::ios::trunc) << "this is not a program\n";
  // An executor that takes any skill without reading its program, so the run goes on
  // until the twin's robot (which does read it) refuses the first dispatched skill.
  json profile = read_json(task / "task_profile.json");
  profile["workflow_config"]["skill_executors"] =
      json::array({{{"name", "prog"}, {"plugin", "rt_executor"}, {"config", {{"duration_s", 1.0}}}}});
  std::ofstream(task / "task_profile.json", std::ios::trunc) << profile.dump(2);
  const fs::path out = dir.path() / "out";
  const int null_fd = ::open("/dev/null", O_WRONLY);
  const pid_t child = start_host({"--task", task.string(), "--speed", "0", "--plugin-path", RUNTIME_TEST_PLUGIN_DIR,
                                  "--out", out.string()},
                                 null_fd);
  ::close(null_fd);
  REQUIRE(child > 0);
  CHECK(wait_exit(child, 240.0) == 1);
  REQUIRE(fs::exists(out / "summary.json"));
  const json summary = read_json(out / "summary.json");
  CHECK(summary["final"] == true);
  CHECK(summary["stopped_by"] == "error");
  CHECK(summary["error"].get<std::string>().find("the program is refused") != std::string::npos);
  CHECK(fs::exists(out / "predicted_track.json"));
}

TEST_CASE("a closed stdout does not kill the run before its outputs are written") {
  aura::test::TempDir dir;
  const fs::path out = dir.path() / "out";
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  ::close(pipe_fds[0]);  // nobody reads: every write to stdout is EPIPE (SIGPIPE unless ignored)
  const pid_t child =
      start_host({"--task", kTask, "--source", "twin", "--max-cycles", "40", "--out", out.string()}, pipe_fds[1]);
  ::close(pipe_fds[1]);
  REQUIRE(child > 0);
  CHECK(wait_exit(child, 120.0) == 0);
  REQUIRE(fs::exists(out / "summary.json"));
  CHECK(read_json(out / "summary.json")["stopped_by"] == "max_cycles");
}
