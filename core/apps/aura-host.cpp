// aura-host: runs an AURA task. A thin main: it parses the command line and calls the
// library's commands (aura/plugin/host_commands.hpp).
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <aura/plugin.h>

#include "aura/plugin/host_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aura-host: watches a person carry out a task and lets a robot assist, with plugins for "
               "perception (monitors), decisions (decision engine) and robot skills (skill executors)."};
  app.set_version_flag("--version", std::string("aura-host ") + aura::plugin::host_version() + " (plugin ABI " +
                                        std::to_string(AURA_ABI_VERSION_MAJOR) + "." +
                                        std::to_string(AURA_ABI_VERSION_MINOR) + ")");

  std::string task_dir;
  std::vector<std::string> plugin_paths;
  bool check = false;
  bool list = false;
  std::string log_level = "info";
  app.add_option("--task", task_dir, "task directory (holding task_profile.json)")->check(CLI::ExistingDirectory);
  app.add_option("--plugin-path", plugin_paths,
                 "extra plugin directory, searched after <task>/plugins and before AURA_PLUGIN_PATH (repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag("--check", check, "load and configure every plugin the task names, print a table, and exit");
  app.add_flag("--list-plugins", list, "list every plugin on the search path and exit");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  CLI11_PARSE(app, argc, argv);

  spdlog::set_level(spdlog::level::from_str(log_level));
  aura::plugin::HostOptions options;
  if (!task_dir.empty()) options.task_dir = std::filesystem::path(task_dir);
  for (const auto& p : plugin_paths) options.plugin_paths.emplace_back(p);

  if (list) return aura::plugin::list_plugins(options, std::cout, std::cerr);
  if (!options.task_dir) {
    std::cerr << "aura-host: nothing to do; give --task DIR (with --check to only check it) or --list-plugins\n"
              << app.help();
    return 2;
  }
  const int rc = aura::plugin::check_task(options, std::cout, std::cerr);
  if (check || rc != 0) return rc;
  std::cout << "aura-host: the runtime (the perception-decision-action cycle) is not built yet; the task's "
               "plugins were checked and nothing was run\n";
  return 0;
}
