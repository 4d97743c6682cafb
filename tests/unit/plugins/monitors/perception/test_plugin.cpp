// The built plugin (aura_perception.so) loaded with dlopen and driven through the C ABI by
// a minimal host table: config errors at create, evidence from frames, capabilities.
#include <dlfcn.h>

#include <string>
#include <vector>

#include <aura/plugin.h>
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include "synthetic_scene.hpp"
#include "temp_dir.hpp"

using namespace aura::perception::test;

namespace {

struct TestHost {
  std::string task;
  std::vector<std::string> evidence;
  std::vector<std::string> logs;
};

TestHost* host_of(aura_host_context* ctx) { return reinterpret_cast<TestHost*>(ctx); }

aura_host_api make_api() {
  aura_host_api api{};
  api.struct_size = sizeof(aura_host_api);
  api.abi_major = AURA_ABI_VERSION_MAJOR;
  api.abi_minor = AURA_ABI_VERSION_MINOR;
  api.log = [](aura_host_context* ctx, aura_log_level, aura_string_view m) {
    host_of(ctx)->logs.emplace_back(m.data, m.size);
  };
  api.now_ns = [](aura_host_context*) -> std::int64_t { return 0; };
  api.emit_evidence = [](aura_host_context* ctx, aura_string_view patch) -> aura_status {
    host_of(ctx)->evidence.emplace_back(patch.data, patch.size);
    return AURA_OK;
  };
  api.read_task = [](aura_host_context* ctx, aura_string_callback cb, void* user) -> aura_status {
    const std::string& t = host_of(ctx)->task;
    cb(user, {t.data(), t.size()});
    return AURA_OK;
  };
  return api;
}

class LoadedPlugin {
 public:
  LoadedPlugin() {
    const std::string path = std::string(AURA_BINARY_DIR) + "/lib/aura/plugins/aura_perception.so";
    handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) FAIL("dlopen " << path << ": " << dlerror());
    auto entry = reinterpret_cast<aura_plugin_entry_fn>(dlsym(handle_, AURA_PLUGIN_ENTRY_NAME));
    REQUIRE(entry);
    descriptor = entry(AURA_ABI_VERSION_MAJOR, AURA_ABI_VERSION_MINOR);
    REQUIRE(descriptor);
  }
  ~LoadedPlugin() { dlclose(handle_); }
  const aura_plugin_descriptor* descriptor = nullptr;

 private:
  void* handle_ = nullptr;
};

std::string task_json() { return nlohmann::json{{"name", "hand_layup"}, {"task_dir", "/tmp"}, {"scene", hand_layup_scene()}}.dump(); }

}  // namespace

TEST_CASE("the plugin describes itself as a monitor with a JSON Schema") {
  LoadedPlugin plugin;
  CHECK(plugin.descriptor->kind == AURA_KIND_MONITOR);
  CHECK(std::string(plugin.descriptor->name) == "perception");
  const auto schema = nlohmann::json::parse(plugin.descriptor->config_schema);
  CHECK(schema["required"] == nlohmann::json({"backend", "regions", "objects"}));
  REQUIRE(plugin.descriptor->monitor);
}

TEST_CASE("create refuses a bad config or ids missing from the scene, naming the pointer") {
  LoadedPlugin plugin;
  const aura_host_api api = make_api();
  TestHost host{task_json(), {}, {}};
  auto create_error = [&](const nlohmann::json& config) {
    const std::string text = config.dump();
    aura_instance* instance = nullptr;
    const aura_status s = plugin.descriptor->create(&api, reinterpret_cast<aura_host_context*>(&host),
                                                    {text.data(), text.size()}, &instance);
    if (s == AURA_OK) {
      plugin.descriptor->destroy(instance);
      return std::string("created");
    }
    const aura_string_view e = plugin.descriptor->last_error(nullptr);
    return std::to_string(s) + ": " + std::string(e.data, e.size);
  };
  nlohmann::json config = two_table_config();
  config["min_overlap"] = "high";
  CHECK_THAT(create_error(config), Catch::StartsWith("2: ") && Catch::Contains("/min_overlap"));
  config = two_table_config();
  config["objects"]["cup"] = {"kettle"};
  CHECK_THAT(create_error(config), Catch::Contains("/objects/cup/0") && Catch::Contains("initial_scene.json"));
  CHECK(create_error(two_table_config()) == "created");
}

TEST_CASE("frames in, evidence out: changes only, overlays written") {
  LoadedPlugin plugin;
  const aura_host_api api = make_api();
  TestHost host{task_json(), {}, {}};
  aura::test::TempDir dir;
  nlohmann::json config = two_table_config();
  config["overlay"] = {{"dir", (dir.path() / "overlays").string()}, {"every_n_frames", 2}};
  const std::string text = config.dump();
  aura_instance* instance = nullptr;
  REQUIRE(plugin.descriptor->create(&api, reinterpret_cast<aura_host_context*>(&host), {text.data(), text.size()},
                                    &instance) == AURA_OK);
  const aura_monitor_api* monitor = plugin.descriptor->monitor;
  const aura_string_view caps = monitor->capabilities(instance);
  CHECK(nlohmann::json::parse(std::string(caps.data, caps.size)) == nlohmann::json::parse(R"({"every_n_frames": 1, "slow": false})"));
  REQUIRE(monitor->start(instance) == AURA_OK);

  const std::vector<int> xs = {450, 450, 450, 150};
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const cv::Mat frame = draw(make_scene({{xs[i], 300}, {540, 300}}, {{150, 400}}));
    aura_frame f{};
    f.struct_size = sizeof(aura_frame);
    f.width = static_cast<std::uint32_t>(frame.cols);
    f.height = static_cast<std::uint32_t>(frame.rows);
    f.stride = static_cast<std::uint32_t>(frame.step);
    f.pixel_format = AURA_PIXEL_BGR8;
    f.timestamp_ns = static_cast<std::int64_t>(i) * 100'000'000;
    f.sequence = i;
    f.stream = {"workspace", 9};
    f.data = frame.data;
    REQUIRE(monitor->on_frame(instance, &f) == AURA_OK);
  }
  REQUIRE(monitor->stop(instance) == AURA_OK);
  plugin.descriptor->destroy(instance);

  REQUIRE(host.evidence.size() == 2);  // frames 1 and 2 changed nothing
  const auto first = nlohmann::json::parse(host.evidence[0]);
  CHECK(first["objects"]["resin_bottle"]["location"] == "storage_area");
  CHECK(first["x-perception"]["overlay"] == (dir.path() / "overlays" / "perception_00000000.png").string());
  const auto last = nlohmann::json::parse(host.evidence[1]);
  CHECK(last["objects"] == nlohmann::json::parse(R"({"resin_bottle": {"location": "workplace"}})"));
  CHECK(last["x-perception"]["frame"] == 3);
  CHECK_FALSE(last["x-perception"].contains("overlay"));  // every 2nd frame: 0 and 2 only
  CHECK(std::filesystem::exists(dir.path() / "overlays" / "perception_00000002.png"));
  CHECK_FALSE(std::filesystem::exists(dir.path() / "overlays" / "perception_00000001.png"));
  const cv::Mat overlay = cv::imread((dir.path() / "overlays" / "perception_00000000.png").string());
  CHECK(overlay.size() == cv::Size(640, 480));
}
