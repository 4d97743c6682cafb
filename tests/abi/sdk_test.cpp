// plugin.hpp's defaults are not silent: a missing now_ns is an error, a throwing
// capabilities()/served() reaches the host as a failure with a reason, emit_evidence's
// status is the caller's to handle (check), a failed create reports through
// create_with_error with no thread-local storage, and the descriptor requires the lowest
// minor whose additions the class uses.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

#include <aura/plugin.hpp>

namespace {

class QuietMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "quiet";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "throws without a message";
  static constexpr const char* kConfigSchema = "{}";
  QuietMonitor(aura::sdk::Host host, std::string_view config) : Monitor(host) {
    if (config == "fail") throw aura::sdk::Error(AURA_INVALID_ARGUMENT, "camera 9 is not connected");
  }
  void on_frame(const aura::sdk::Frame&) override {}
  std::string capabilities() const override { throw std::runtime_error(""); }
};

class TypedMonitor : public QuietMonitor {
 public:
  static constexpr std::uint32_t kAbiMinor = 2;  // names 1.2's "typed_input"
  using QuietMonitor::QuietMonitor;
};

class Describing : public aura::sdk::DecisionEngine {
 public:
  static constexpr const char* kName = "describing";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "describes itself";
  static constexpr const char* kConfigSchema = "{}";
  Describing(aura::sdk::Host host, std::string_view) : DecisionEngine(host) {}
  std::string decide(std::string_view) override { return R"({"type": "WAIT"})"; }
  std::string describe(std::string_view format) override {
    if (format != "text") throw aura::sdk::Error(AURA_NOT_SUPPORTED, "text only");
    return "selector x";
  }
};

void keep(void* user, aura_string_view text) { static_cast<std::string*>(user)->assign(text.data, text.size); }

aura_host_api full_host() {
  aura_host_api api{};
  api.struct_size = sizeof(aura_host_api);
  return api;
}

}  // namespace

TEST_CASE("sdk: a host table without now_ns is an error, not time 0") {
  const aura_host_api api = full_host();  // every service NULL
  const aura::sdk::Host host(&api, nullptr);
  try {
    (void)host.now_ns();
    FAIL("now_ns returned a time");
  } catch (const aura::sdk::Error& e) {
    CHECK(e.status() == AURA_NOT_SUPPORTED);
    CHECK(std::string(e.what()) == "host does not offer now_ns");
  }
}

TEST_CASE("sdk: check passes a refused host service on as an Error naming the call and status") {
  CHECK_NOTHROW(aura::sdk::check(AURA_OK, "emit_evidence"));
  try {
    aura::sdk::check(AURA_STOPPED, "gesture: emit_evidence");
    FAIL("no throw");
  } catch (const aura::sdk::Error& e) {
    CHECK(e.status() == AURA_STOPPED);
    CHECK(std::string(e.what()) == "gesture: emit_evidence failed with AURA_STOPPED");
  }
}

TEST_CASE("sdk: a throwing capabilities() answers {NULL, 0} with a reason, never the defaults") {
  const aura_plugin_descriptor* d = aura::sdk::detail::Glue<QuietMonitor>::descriptor();
  const aura_host_api api = full_host();
  aura_instance* self = nullptr;
  std::string why;
  REQUIRE(d->create_with_error(&api, nullptr, {"{}", 2}, &self, &keep, &why) == AURA_OK);
  const aura_string_view caps = d->monitor->capabilities(self);
  CHECK(caps.data == nullptr);
  const aura_string_view reason = d->last_error(self);
  CHECK(std::string(reason.data, reason.size) == "an exception without a message");
  d->destroy(self);
}

TEST_CASE("sdk: create_with_error reports a failed create through its callback") {
  const aura_plugin_descriptor* d = aura::sdk::detail::Glue<QuietMonitor>::descriptor();
  const aura_host_api api = full_host();
  aura_instance* self = reinterpret_cast<aura_instance*>(&self);  // must be reset to NULL
  std::string why;
  CHECK(d->create_with_error(&api, nullptr, {"fail", 4}, &self, &keep, &why) == AURA_INVALID_ARGUMENT);
  CHECK(self == nullptr);
  CHECK(why == "camera 9 is not connected");
  // The 1.0 path still answers older hosts, through last_error(NULL).
  CHECK(d->create(&api, nullptr, {"fail", 4}, &self) == AURA_INVALID_ARGUMENT);
  const aura_string_view reason = d->last_error(nullptr);
  CHECK(std::string(reason.data, reason.size) == "camera 9 is not connected");
}

TEST_CASE("sdk: the descriptor requires the lowest minor the class needs; describe needs 1.4") {
  CHECK(aura::sdk::detail::Glue<QuietMonitor>::descriptor()->abi_minor == 0);
  CHECK(aura::sdk::detail::Glue<TypedMonitor>::descriptor()->abi_minor == 2);
  const aura_plugin_descriptor* d = aura::sdk::detail::Glue<Describing>::descriptor();
  CHECK(d->abi_minor == 4);
  REQUIRE(d->decision_engine->describe != nullptr);
  const aura_host_api api = full_host();
  aura_instance* self = nullptr;
  REQUIRE(d->create(&api, nullptr, {"{}", 2}, &self) == AURA_OK);
  std::string text;
  CHECK(d->decision_engine->describe(self, {"text", 4}, &keep, &text) == AURA_OK);
  CHECK(text == "selector x");
  CHECK(d->decision_engine->describe(self, {"dot", 3}, &keep, &text) == AURA_NOT_SUPPORTED);
  d->destroy(self);
}
