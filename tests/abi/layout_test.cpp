// The plugin ABI's layout: C and C++ agree on every struct, and the layout is the one
// published for ABI 1.4 (1.1 and 1.3 each appended one field, 1.2 changed no struct, 1.4
// appended three host services, describe and two descriptor fields) on LP64 (x86_64,
// aarch64). A change here breaks every plugin already built: plugin.h is append-only.
#include <catch2/catch.hpp>

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <aura/plugin.h>
#include <aura/plugin.hpp>

#include "layout_c99.h"

namespace {

std::map<std::string, std::size_t> facts_cpp() {
  std::map<std::string, std::size_t> out;
#define AURA_SIZE(type) out["sizeof(" #type ")"] = sizeof(type);
#define AURA_FIELD(type, field) out["offsetof(" #type ", " #field ")"] = offsetof(type, field);
#include "layout_list.h"
#undef AURA_SIZE
#undef AURA_FIELD
  out["AURA_ABI_VERSION_MAJOR"] = AURA_ABI_VERSION_MAJOR;
  out["AURA_ABI_VERSION_MINOR"] = AURA_ABI_VERSION_MINOR;
  return out;
}

std::map<std::string, std::size_t> facts_c() {
  std::size_t n = 0;
  const aura_abi_fact* facts = aura_abi_facts_c(&n);
  std::map<std::string, std::size_t> out;
  for (std::size_t i = 0; i < n; ++i) out[facts[i].name] = facts[i].value;
  return out;
}

}  // namespace

TEST_CASE("abi: the C compiler and the C++ compiler lay out every struct alike") {
  const auto c = facts_c();
  const auto cpp = facts_cpp();
  CHECK(c.size() == 71);  // 8 sizes, 61 fields, 2 versions
  CHECK(c == cpp);
}

TEST_CASE("abi: the published 1.4 layout (LP64): 1.0 plus what 1.1, 1.3 and 1.4 appended at the ends") {
  static_assert(sizeof(void*) == 8, "the published layout is for LP64 targets");
  const std::map<std::string, std::size_t> published = {
      {"sizeof(aura_string_view)", 16},
      {"offsetof(aura_string_view, data)", 0},
      {"offsetof(aura_string_view, size)", 8},
      {"sizeof(aura_host_api)", 104},  // 80 up to 1.3
      {"offsetof(aura_host_api, struct_size)", 0},
      {"offsetof(aura_host_api, abi_major)", 4},
      {"offsetof(aura_host_api, abi_minor)", 8},
      {"offsetof(aura_host_api, log)", 16},
      {"offsetof(aura_host_api, now_ns)", 24},
      {"offsetof(aura_host_api, emit_evidence)", 32},
      {"offsetof(aura_host_api, read_world)", 40},
      {"offsetof(aura_host_api, read_task)", 48},
      {"offsetof(aura_host_api, model_chat)", 56},
      {"offsetof(aura_host_api, run_finished)", 64},
      {"offsetof(aura_host_api, read_run)", 72},  // 1.1
      {"offsetof(aura_host_api, get_string)", 80},  // 1.4
      {"offsetof(aura_host_api, get_number)", 88},  // 1.4
      {"offsetof(aura_host_api, get_bool)", 96},    // 1.4
      {"sizeof(aura_frame)", 64},
      {"offsetof(aura_frame, struct_size)", 0},
      {"offsetof(aura_frame, width)", 4},
      {"offsetof(aura_frame, height)", 8},
      {"offsetof(aura_frame, stride)", 12},
      {"offsetof(aura_frame, pixel_format)", 16},
      {"offsetof(aura_frame, timestamp_ns)", 24},
      {"offsetof(aura_frame, sequence)", 32},
      {"offsetof(aura_frame, stream)", 40},
      {"offsetof(aura_frame, data)", 56},
      {"sizeof(aura_monitor_api)", 48},
      {"offsetof(aura_monitor_api, struct_size)", 0},
      {"offsetof(aura_monitor_api, start)", 8},
      {"offsetof(aura_monitor_api, stop)", 16},
      {"offsetof(aura_monitor_api, on_frame)", 24},
      {"offsetof(aura_monitor_api, on_event)", 32},
      {"offsetof(aura_monitor_api, capabilities)", 40},
      {"sizeof(aura_run_status)", 32},
      {"offsetof(aura_run_status, struct_size)", 0},
      {"offsetof(aura_run_status, state)", 4},
      {"offsetof(aura_run_status, progress)", 8},
      {"offsetof(aura_run_status, message)", 16},
      {"sizeof(aura_skill_executor_api)", 48},  // 40 up to 1.2
      {"offsetof(aura_skill_executor_api, struct_size)", 0},
      {"offsetof(aura_skill_executor_api, served)", 8},
      {"offsetof(aura_skill_executor_api, start)", 16},
      {"offsetof(aura_skill_executor_api, status)", 24},
      {"offsetof(aura_skill_executor_api, cancel)", 32},
      {"offsetof(aura_skill_executor_api, maintain)", 40},  // 1.3
      {"sizeof(aura_decision_engine_api)", 32},  // 24 up to 1.3
      {"offsetof(aura_decision_engine_api, struct_size)", 0},
      {"offsetof(aura_decision_engine_api, decide)", 8},
      {"offsetof(aura_decision_engine_api, reset)", 16},
      {"offsetof(aura_decision_engine_api, describe)", 24},  // 1.4
      {"sizeof(aura_plugin_descriptor)", 112},  // 96 up to 1.3
      {"offsetof(aura_plugin_descriptor, struct_size)", 0},
      {"offsetof(aura_plugin_descriptor, abi_major)", 4},
      {"offsetof(aura_plugin_descriptor, abi_minor)", 8},
      {"offsetof(aura_plugin_descriptor, kind)", 12},
      {"offsetof(aura_plugin_descriptor, name)", 16},
      {"offsetof(aura_plugin_descriptor, version)", 24},
      {"offsetof(aura_plugin_descriptor, description)", 32},
      {"offsetof(aura_plugin_descriptor, config_schema)", 40},
      {"offsetof(aura_plugin_descriptor, create)", 48},
      {"offsetof(aura_plugin_descriptor, destroy)", 56},
      {"offsetof(aura_plugin_descriptor, last_error)", 64},
      {"offsetof(aura_plugin_descriptor, monitor)", 72},
      {"offsetof(aura_plugin_descriptor, skill_executor)", 80},
      {"offsetof(aura_plugin_descriptor, decision_engine)", 88},
      {"offsetof(aura_plugin_descriptor, create_with_error)", 96},  // 1.4
      {"offsetof(aura_plugin_descriptor, sdk_abi_minor)", 104},     // 1.4
      {"AURA_ABI_VERSION_MAJOR", 1},
      {"AURA_ABI_VERSION_MINOR", 4},
  };
  const auto actual = facts_cpp();
  CHECK(actual.size() == published.size());  // every struct and field has a published value
  for (const auto& [name, value] : published) {
    INFO(name);
    REQUIRE(actual.count(name) == 1);
    CHECK(actual.at(name) == value);
  }
}

TEST_CASE("abi: status codes, kinds and run states keep their values") {
  CHECK(AURA_OK == 0);
  CHECK(AURA_ERROR == 1);
  CHECK(AURA_INVALID_ARGUMENT == 2);
  CHECK(AURA_NOT_SUPPORTED == 3);
  CHECK(AURA_NOT_FOUND == 4);
  CHECK(AURA_BUSY == 5);
  CHECK(AURA_STOPPED == 6);
  CHECK(AURA_KIND_MONITOR == 1);
  CHECK(AURA_KIND_SKILL_EXECUTOR == 2);
  CHECK(AURA_KIND_DECISION_ENGINE == 3);
  CHECK(AURA_RUN_RUNNING == 1);
  CHECK(AURA_RUN_SUCCEEDED == 2);
  CHECK(AURA_RUN_FAILED == 3);
  CHECK(AURA_RUN_CANCELLED == 4);
  static_assert(std::is_same_v<aura_run_state, std::int32_t>, "run states keep their 1.0 type");
  CHECK(AURA_DOCUMENT_CONFIG == 1);
  CHECK(AURA_DOCUMENT_TASK == 2);
  CHECK(AURA_DOCUMENT_RUN == 3);
  CHECK(std::string(AURA_PLUGIN_ENTRY_NAME) == "aura_plugin_entry");
}

TEST_CASE("abi: AURA_HAS_FIELD from C sees only fields inside struct_size") {
  const auto old_size = static_cast<std::uint32_t>(offsetof(aura_monitor_api, on_event));  // ends after on_frame
  CHECK(aura_abi_has_field_c(old_size, 0) == 1);
  CHECK(aura_abi_has_field_c(old_size, 1) == 0);
  CHECK(aura_abi_has_field_c(old_size, 2) == 0);
  CHECK(aura_abi_has_field_c(sizeof(aura_monitor_api), 2) == 1);
}

namespace {
aura_status serve_run(aura_host_context*, aura_string_callback callback, void* user) {
  static const char text[] = "{\"source\": null}";
  callback(user, aura_string_view{text, sizeof text - 1});
  return AURA_OK;
}
}  // namespace

TEST_CASE("abi: read_run (1.1) is seen only in a host table that is large enough") {
  const auto v10_size = static_cast<std::uint32_t>(offsetof(aura_host_api, read_run));  // a 1.0 host
  CHECK(aura_abi_host_has_read_run_c(v10_size) == 0);
  CHECK(aura_abi_host_has_read_run_c(sizeof(aura_host_api)) == 1);

  aura_host_api api{};
  api.struct_size = sizeof(aura_host_api);
  api.read_run = &serve_run;
  const aura::sdk::Host host(&api, nullptr);
  REQUIRE(host.read_run().has_value());
  CHECK(*host.read_run() == "{\"source\": null}");

  // A 1.0 host: the wrapper must not read past struct_size, even if memory there is set.
  api.struct_size = v10_size;
  CHECK_FALSE(host.read_run().has_value());
  api.struct_size = sizeof(aura_host_api);
  api.read_run = nullptr;  // a 1.1 host that leaves it out
  CHECK_FALSE(host.read_run().has_value());
}

namespace {

// Two C++ executors through plugin.hpp: one without maintain, one with.
class Plain : public aura::sdk::SkillExecutor {
 public:
  static constexpr const char* kName = "plain";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "no maintain";
  static constexpr const char* kConfigSchema = "{}";
  Plain(aura::sdk::Host host, std::string_view) : SkillExecutor(host) {}
  std::string served() const override { return "{}"; }
  std::uint64_t start(std::string_view) override { return 1; }
  aura::sdk::RunStatus status(std::uint64_t) override { return {}; }
  void cancel(std::uint64_t) override {}
};

class Maintained : public Plain {
 public:
  using Plain::Plain;
  std::string maintain(std::string_view request) override {
    if (request == "throw") throw std::logic_error("escaped");
    return "{\"answer\": 1}";
  }
};

void collect(void* user, aura_string_view text) { static_cast<std::string*>(user)->assign(text.data, text.size); }

}  // namespace

TEST_CASE("abi: maintain (1.3) is seen only in an executor table that is large enough") {
  const auto v12_size = static_cast<std::uint32_t>(offsetof(aura_skill_executor_api, maintain));  // a 1.2 table
  CHECK(aura_abi_executor_has_maintain_c(v12_size) == 0);
  CHECK(aura_abi_executor_has_maintain_c(sizeof(aura_skill_executor_api)) == 1);
}

TEST_CASE("abi: plugin.hpp requires 1.0 for an executor without maintain, 1.3 with it") {
  const aura_plugin_descriptor* plain = aura::sdk::detail::Glue<Plain>::descriptor();
  CHECK(plain->abi_minor == 0);  // uses nothing newer than 1.0: loads on every 1.x host
  CHECK(plain->sdk_abi_minor == AURA_ABI_VERSION_MINOR);  // built with this SDK, apart from what it requires
  CHECK(plain->skill_executor->maintain == nullptr);
  const aura_plugin_descriptor* maintained = aura::sdk::detail::Glue<Maintained>::descriptor();
  CHECK(maintained->abi_minor == 3);
  REQUIRE(maintained->skill_executor->maintain != nullptr);

  aura_host_api api{};
  api.struct_size = sizeof(aura_host_api);
  aura_instance* self = nullptr;
  REQUIRE(maintained->create(&api, nullptr, aura_string_view{"{}", 2}, &self) == AURA_OK);
  std::string answer;
  CHECK(maintained->skill_executor->maintain(self, aura_string_view{"{}", 2}, &collect, &answer) == AURA_OK);
  CHECK(answer == "{\"answer\": 1}");
  // An exception stops at the boundary: a status and last_error.
  CHECK(maintained->skill_executor->maintain(self, aura_string_view{"throw", 5}, &collect, &answer) == AURA_ERROR);
  const aura_string_view why = maintained->last_error(self);
  CHECK(std::string(why.data, why.size) == "escaped");
  maintained->destroy(self);
}
