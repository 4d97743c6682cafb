#include "parquet_tool.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

extern char** environ;

namespace aura::exporter {
namespace fs = std::filesystem;

fs::path default_parquet_writer() {
  if (const char* env = std::getenv("AURA_PARQUET_WRITER"); env != nullptr && *env != '\0') return env;
  return fs::path(AURA_SOURCE_DIR) / "tools" / "lerobot-parquet" / "write_parquet.mjs";
}

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Runs node SCRIPT SPEC with stderr into LOG; returns the exit status (-1: could not start).
int run_node(const std::string& node, const fs::path& script, const fs::path& spec, const fs::path& log, int& spawn_error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args{node, script.string(), spec.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  spawn_error = posix_spawnp(&pid, node.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

void write_parquet_tables(const nlohmann::json& spec, const fs::path& work_dir, const fs::path& script,
                          const std::string& node) {
  if (!fs::is_regular_file(script))
    throw std::runtime_error("the Parquet writer " + script.string() +
                             " is not there (set AURA_PARQUET_WRITER or --parquet-writer to tools/lerobot-parquet/write_parquet.mjs)");
  const fs::path spec_file = work_dir / ".parquet-spec.json";
  const fs::path log_file = work_dir / ".parquet-writer.log";
  {
    std::ofstream out(spec_file);
    out << spec.dump();
    if (!out) throw std::runtime_error(spec_file.string() + ": cannot write");
  }
  int spawn_error = 0;
  const int status = run_node(node, script, spec_file, log_file, spawn_error);
  const std::string log = fs::exists(log_file) ? read_text(log_file) : std::string();
  fs::remove(spec_file);
  fs::remove(log_file);
  if (status == -1 && spawn_error == ENOENT)
    throw std::runtime_error("'" + node + "' (Node.js, needed to write the Parquet files) was not found: install it " +
                             "(Debian: apt-get install nodejs npm; scripts/setup.sh does), then run scripts/setup.sh " +
                             "for the writer's npm packages");
  if (status == -1)
    throw std::runtime_error("cannot start '" + node + "': " + std::strerror(spawn_error));
  if (status == 3)
    throw std::runtime_error("the Parquet writer's npm packages are missing: " + log);
  if (status != 0)
    throw std::runtime_error("the Parquet writer " + script.string() + " failed (exit " + std::to_string(status) +
                             "): " + (log.empty() ? "no message" : log));
}

}  // namespace aura::exporter
