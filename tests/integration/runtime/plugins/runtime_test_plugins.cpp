// Plugins for the runtime integration test, one per behaviour the cycle must handle.
// Built several times with a different RUNTIME_TEST_PLUGIN each (see CMakeLists.txt).
#include <aura/plugin.hpp>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

// A named namespace: each build of this file uses one of the classes, and clang warns about
// the unused constants of the others when they have internal linkage.
namespace rt_test {

// Finds `"key": <number>` in a flat JSON object (enough for these configs).
double config_number(std::string_view json, const std::string& key, double fallback) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string_view::npos) return fallback;
  const auto colon = json.find(':', at);
  return std::stod(std::string(json.substr(colon + 1, 32)));
}

// Sees every frame; reports how many it has seen and completes the "observe" step after
// 60 frames.
class CountingMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "rt_counting";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "counts frames (runtime test)";
  static constexpr const char* kConfigSchema = R"({"type": "object", "additionalProperties": false})";
  CountingMonitor(aura::sdk::Host host, std::string_view) : Monitor(host) {}
  void on_frame(const aura::sdk::Frame& frame) override {
    if (frame.width == 0 || frame.data == nullptr) throw std::runtime_error("empty frame");
    ++seen_;
    std::string patch = "{\"state\": {\"frames_seen\": " + std::to_string(seen_) + "}";
    if (seen_ == 60) patch += ", \"steps\": {\"observe\": \"completed\"}";
    aura::sdk::check(host().emit_evidence(patch + "}"), "emit_evidence");
  }

 private:
  std::int64_t seen_ = 0;
};

// A slow monitor: sleeps sleep_s of wall time per call, then reports a result.
class SleepyMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "rt_sleepy";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "sleeps per call (runtime test)";
  static constexpr const char* kConfigSchema =
      R"({"type": "object", "properties": {"sleep_s": {"type": "number", "minimum": 0}}, "additionalProperties": false})";
  SleepyMonitor(aura::sdk::Host host, std::string_view config)
      : Monitor(host), sleep_s_(config_number(config, "sleep_s", 2.0)) {}
  std::string capabilities() const override {
    return R"({"slow": true, "latency_s": 2.0})";
  }
  void on_frame(const aura::sdk::Frame&) override {
    std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s_));
    ++calls_;
    aura::sdk::check(host().emit_evidence("{\"state\": {\"slow_results\": " + std::to_string(calls_) + "}}"),
                     "emit_evidence");
  }

 private:
  double sleep_s_;
  std::int64_t calls_ = 0;
};

// Finds `"key": "<text>"` in a flat JSON object.
std::string config_text(std::string_view json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string_view::npos) return {};
  const auto open = json.find('"', json.find(':', at));
  const auto close = json.find('"', open + 1);
  return std::string(json.substr(open + 1, close - open - 1));
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A wrist-IMU stand-in: writes the state variable operator_sudden_motion on every frame,
// false before frame `at_frame` and true from it on (a state write, no event).
class HazardMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "rt_hazard";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "raises operator_sudden_motion at a frame (runtime test)";
  static constexpr const char* kConfigSchema =
      R"({"type": "object", "properties": {"at_frame": {"type": "integer", "minimum": 0}}, "additionalProperties": false})";
  HazardMonitor(aura::sdk::Host host, std::string_view config)
      : Monitor(host), at_frame_(static_cast<std::int64_t>(config_number(config, "at_frame", 90))) {}
  void on_frame(const aura::sdk::Frame&) override {
    const bool moving = seen_++ >= at_frame_;
    const auto status = host().emit_evidence(std::string("{\"state\": {\"operator_sudden_motion\": ") +
                                             (moving ? "true" : "false") + "}}");
    if (status != AURA_OK) throw std::runtime_error("evidence refused");
  }

 private:
  std::int64_t at_frame_;
  std::int64_t seen_ = 0;
};

// Hangs once: at frame `at_frame` its on_frame sleeps `hang_s` of wall time. Before it
// hangs it touches `marker` (when given) and reports when the hang began.
class HangingMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "rt_hanging";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "hangs in one call (runtime test)";
  static constexpr const char* kConfigSchema =
      R"({"type": "object", "properties": {"at_frame": {"type": "integer", "minimum": 0},
          "hang_s": {"type": "number", "minimum": 0}, "marker": {"type": "string"}}, "additionalProperties": false})";
  HangingMonitor(aura::sdk::Host host, std::string_view config)
      : Monitor(host),
        at_frame_(static_cast<std::int64_t>(config_number(config, "at_frame", 90))),
        hang_s_(config_number(config, "hang_s", 15.0)),
        marker_(config_text(config, "marker")) {}
  void on_frame(const aura::sdk::Frame&) override {
    if (seen_++ != at_frame_) return;
    const auto status = host().emit_evidence("{\"extensions\": {\"rt_hanging\": {\"hang_started_ns\": " +
                                             std::to_string(steady_ns()) + "}}}");
    if (status != AURA_OK) throw std::runtime_error("evidence refused");
    if (!marker_.empty()) std::ofstream(marker_) << "hanging\n";
    std::this_thread::sleep_for(std::chrono::duration<double>(hang_s_));
  }

 private:
  std::int64_t at_frame_;
  double hang_s_;
  std::string marker_;
  std::int64_t seen_ = 0;
};

// A 10 kHz sensor stand-in: emits `per_frame` patches on every frame (334 at 30 fps is
// 10 kHz) and takes AURA_BUSY (over its rate) as the host's answer, not as a failure. With
// "nul": true its first call also emits a view whose size counts a NUL and a tail, and
// reports the status it got as extensions.flood.nul_status, and logs a line with a NUL.
class FloodMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "rt_flood";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "emits evidence at a high rate (runtime test)";
  static constexpr const char* kConfigSchema =
      R"({"type": "object", "properties": {"per_frame": {"type": "integer", "minimum": 0},
          "nul": {"type": "boolean"}}, "additionalProperties": false})";
  FloodMonitor(aura::sdk::Host host, std::string_view config)
      : Monitor(host),
        per_frame_(static_cast<std::int64_t>(config_number(config, "per_frame", 334))),
        nul_(nlohmann::json::parse(config).value("nul", false)) {}
  void on_frame(const aura::sdk::Frame&) override {
    if (nul_ && frames_ == 0) {
      static constexpr char kText[] = "{\"extensions\": {\"flood\": {\"head\": 1}}}\0{\"tail\": 2}";
      const aura_status status = host().emit_evidence(std::string_view(kText, sizeof kText - 1));
      static constexpr char kLog[] = "before\0after";
      host().warn(std::string_view(kLog, sizeof kLog - 1));
      aura::sdk::check(host().emit_evidence("{\"extensions\": {\"flood\": {\"nul_status\": " +
                                            std::to_string(status) + "}}}"),
                       "emit_evidence");
    }
    ++frames_;
    for (std::int64_t i = 0; i < per_frame_; ++i) {
      const aura_status status = host().emit_evidence("{\"extensions\": {\"flood\": {\"frame\": " +
                                                      std::to_string(frames_) + ", \"i\": " + std::to_string(i) + "}}}");
      if (status != AURA_OK && status != AURA_BUSY) aura::sdk::check(status, "emit_evidence");
    }
  }

 private:
  std::int64_t per_frame_;
  bool nul_;
  std::int64_t frames_ = 0;
};

// Throws from every on_frame.
class FailingMonitor : public aura::sdk::Monitor {
 public:
  static constexpr const char* kName = "rt_failing";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "fails every call (runtime test)";
  static constexpr const char* kConfigSchema = R"({"type": "object"})";
  FailingMonitor(aura::sdk::Host host, std::string_view) : Monitor(host) {}
  void on_frame(const aura::sdk::Frame&) override { throw std::runtime_error("camera cable unplugged"); }
};

// Asks for "wave" once the observe step is done and the robot is idle (or answers the
// config's "answer" text instead, a malformed decision for instance); otherwise WAIT.
class TestEngine : public aura::sdk::DecisionEngine {
 public:
  static constexpr const char* kName = "rt_engine";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "a minimal engine (runtime test)";
  static constexpr const char* kConfigSchema = R"({"type": "object", "properties": {"answer": {"type": "string"}}})";
  TestEngine(aura::sdk::Host host, std::string_view config)
      : DecisionEngine(host), answer_(nlohmann::json::parse(config).value("answer", "")) {}
  std::string decide(std::string_view text) override {
    const auto world = nlohmann::json::parse(text);
    const bool observed = world["steps"].value("observe", "") == "completed";
    const bool waved = world["state"].value("waved", false);
    const bool idle = world["robot"].value("status", "") == "idle";
    if (observed && !waved && idle) {
      if (!answer_.empty()) return answer_;
      return R"({"type": "EXECUTE_ACTION", "action": "wave", "target": null, "confidence": 1.0, "trace": ["observe done; robot idle"]})";
    }
    return R"({"type": "WAIT", "action": null, "target": null, "confidence": 1.0, "trace": ["nothing to do"]})";
  }

 private:
  std::string answer_;
};

// Runs each skill for duration_s of host time (media time offline).
class TimedExecutor : public aura::sdk::SkillExecutor {
 public:
  static constexpr const char* kName = "rt_executor";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription = "skills that take a fixed time (runtime test)";
  static constexpr const char* kConfigSchema =
      R"({"type": "object", "properties": {"duration_s": {"type": "number", "minimum": 0}}, "additionalProperties": false})";
  TimedExecutor(aura::sdk::Host host, std::string_view config)
      : SkillExecutor(host), duration_ns_(static_cast<std::int64_t>(config_number(config, "duration_s", 1.0) * 1e9)) {}
  std::string served() const override { return R"({"executors": ["rt_executor"], "skills": "*"})"; }
  std::uint64_t start(std::string_view) override {
    started_ns_ = host().now_ns();
    cancelled_ = false;
    return ++run_;
  }
  aura::sdk::RunStatus status(std::uint64_t run) override {
    if (run != run_) throw aura::sdk::Error(AURA_NOT_FOUND, "no such run");
    const std::int64_t elapsed = host().now_ns() - started_ns_;
    aura::sdk::RunStatus s;
    s.progress = std::min(1.0, static_cast<double>(elapsed) / static_cast<double>(duration_ns_));
    s.state = cancelled_ ? AURA_RUN_CANCELLED : elapsed >= duration_ns_ ? AURA_RUN_SUCCEEDED : AURA_RUN_RUNNING;
    if (cancelled_) s.message = "cancelled";
    return s;
  }
  // Stands for the backend's stop: reports when it came (steady clock) as evidence.
  void cancel(std::uint64_t run) override {
    if (run != run_ || cancelled_) return;
    cancelled_ = true;
    aura::sdk::check(host().emit_evidence("{\"extensions\": {\"rt_executor\": {\"cancelled_ns\": " +
                                          std::to_string(steady_ns()) + "}}}"),
                     "emit_evidence");
  }

 private:
  std::int64_t duration_ns_;
  std::int64_t started_ns_ = 0;
  std::uint64_t run_ = 0;
  bool cancelled_ = false;
};

}  // namespace rt_test

AURA_PLUGIN(rt_test::RUNTIME_TEST_PLUGIN)
