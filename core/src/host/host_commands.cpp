#include "aura/host/host_commands.hpp"

#include <fstream>
#include <sstream>

#include "aura/json/parse.hpp"
#include "aura/plugin/errors.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/plugin/registry.hpp"
#include "aura/plugin/task_plugins.hpp"

namespace aura::host {
namespace {

namespace fs = std::filesystem;

}  // namespace

const char* host_version() { return AURA_VERSION; }

ProfileWorkflow read_profile_workflow(const fs::path& task_dir, std::vector<Diagnostic>& out) {
  ProfileWorkflow result;
  result.file = task_dir / "task_profile.json";
  const std::string file = result.file.string();
  std::ifstream in(result.file, std::ios::binary);
  if (!in) {
    std::error_code ec;
    const bool yaml = fs::exists(task_dir / "task_profile.yaml", ec);
    out.push_back(Diagnostic{file, "", 0, 0,
                             yaml ? "cannot open the file; this host reads only JSON profiles: convert "
                                    "task_profile.yaml to task_profile.json"
                                  : "cannot open the file (is " + task_dir.string() + " a task directory?)"});
    return result;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  auto parsed = aura::json::parse_text(text, file, out);
  if (!parsed) {
    constexpr std::string_view kNoise = "syntax error while parsing value - ";
    std::string& message = out.back().message;
    if (auto pos = message.find(kNoise); pos != std::string::npos) message.erase(pos, kNoise.size());
    return result;
  }
  result.profile = std::move(*parsed);
  if (!result.profile.is_object()) {
    out.push_back(Diagnostic{file, "", 0, 0, "found " + std::string(result.profile.type_name()) + ", expected object"});
    return result;
  }
  auto it = result.profile.find("workflow_config");
  if (it == result.profile.end()) {
    out.push_back(Diagnostic{file, "", 0, 0, "missing required field \"workflow_config\""});
    return result;
  }
  result.workflow = task::parse_workflow_config(*it, file, "/workflow_config", out);
  return result;
}

int list_plugins(const HostOptions& options, std::ostream& out, std::ostream& err) {
  const plugin::SearchPath search = plugin::SearchPath::from_environment(options.task_dir, options.plugin_paths);
  out << "search path:\n";
  for (const auto& dir : search.dirs()) {
    std::error_code ec;
    out << "  " << dir.path.string() << " (" << dir.origin << (fs::is_directory(dir.path, ec) ? "" : ", does not exist")
        << ")\n";
  }
  plugin::Registry registry(search);
  int failures = 0;
  for (const auto& file : search.all_plugin_files()) {
    try {
      registry.load_file(file);
    } catch (const plugin::PluginError& e) {
      err << "error: " << e.what() << '\n';
      ++failures;
    }
  }
  const auto plugins = registry.plugins();
  out << plugins.size() << " plugin(s)\n";
  for (const auto& p : plugins) {
    out << "  " << p.name << "  " << to_string(p.kind) << "  " << p.version << "  ABI " << p.abi_major << '.'
        << p.abi_minor << "  " << p.path.string() << '\n';
    if (!p.description.empty()) out << "      " << p.description << '\n';
  }
  return failures == 0 ? 0 : 1;
}

int check_task(const HostOptions& options, std::ostream& out, std::ostream& err) {
  if (!options.task_dir) {
    err << "error: --check needs --task DIR\n";
    return 2;
  }
  const fs::path task_dir = fs::absolute(*options.task_dir).lexically_normal();
  std::vector<Diagnostic> diagnostics;
  const ProfileWorkflow profile = read_profile_workflow(task_dir, diagnostics);
  if (!diagnostics.empty()) {
    for (const auto& d : diagnostics) err << "error: " << d.to_string() << '\n';
    err << "check failed: " << diagnostics.size() << " error(s) in the task profile\n";
    return 1;
  }

  const nlohmann::json task = {{"name", profile.profile.value("name", task_dir.filename().string())},
                               {"task_dir", task_dir.string()},
                               {"profile", profile.profile}};
  plugin::DefaultHostServices services("{}", task.dump());
  plugin::Registry registry(plugin::SearchPath::from_environment(task_dir, options.plugin_paths));
  const plugin::TaskPlugins plugins = plugin::instantiate_task_plugins(profile.workflow, profile.file.string(), registry, services);

  out << "task " << task_dir.string() << ": " << plugins.rows.size() << " plugin use(s)\n";
  plugin::write_instance_table(out, plugins.rows);
  if (!plugins.ok()) {
    for (const auto& e : plugins.errors) err << "error: " << e << '\n';
    err << "check failed: " << plugins.errors.size() << " error(s)\n";
    return 1;
  }
  out << "check passed\n";
  return 0;
}

}  // namespace aura::host
