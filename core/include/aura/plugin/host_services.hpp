// aura/plugin/host_services.hpp -- the host's side of aura_host_api, as a C++ interface.
//
// Every plugin instance gets an aura_host_api table whose functions land here, with the
// name of the instance that called. The runtime implements HostServices (evidence goes to
// the world model's single writer, read_world serves the current snapshot, model_chat the
// model client); DefaultHostServices is a complete, self-contained implementation for
// `aura-host --check`, tools and tests.
//
// THREAD: every member may be called from any thread at once (plugins call host services
// from their own threads); implementations must be thread-safe. Arguments are borrowed:
// copy what you keep. No member may let an exception escape into a plugin: the C glue
// catches everything and answers AURA_ERROR, but implementations should not rely on it.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include <aura/plugin.h>

#include "aura/model/errors.hpp"

namespace aura::plugin {

class HostServices {
 public:
  virtual ~HostServices() = default;

  virtual void log(const std::string& instance, aura_log_level level, std::string_view message) = 0;
  virtual std::int64_t now_ns() = 0;

  // `patch` is already parsed and known to be a JSON object. Return AURA_OK when accepted.
  virtual aura_status emit_evidence(const std::string& instance, nlohmann::json patch) = 0;

  // Current world snapshot / loaded task, as JSON text.
  virtual std::string read_world() = 0;
  virtual std::string read_task() = 0;

  // Chat completion; on AURA_OK `response` holds the response body (JSON text).
  virtual aura_status model_chat(const std::string& instance, std::string_view request_json,
                                 std::string& response) = 0;

  virtual void run_finished(const std::string& instance, std::uint64_t run, std::int32_t state,
                            std::string_view message) = 0;

  // What the run is made of, as JSON text (aura_host_api::read_run): task_dir, output_dir,
  // clock, source. This default says "no run": every member null.
  virtual std::string read_run();
};

// read_run's answer when the host runs no source.
nlohmann::json no_run_json(const std::string& task_dir = {});

struct Evidence {
  std::string source;  // instance name
  nlohmann::json patch;
  std::int64_t time_ns = 0;
};

struct RunReport {
  std::string source;
  std::uint64_t run = 0;
  std::int32_t state = 0;
  std::string message;
};

// Logs through spdlog (logger "plugin"), steady clock, records evidence and run reports
// in memory, serves fixed world/task/run JSON, and has no model client (AURA_NOT_SUPPORTED).
class DefaultHostServices : public HostServices {
 public:
  explicit DefaultHostServices(std::string world_json = "{}", std::string task_json = "{}");

  void log(const std::string& instance, aura_log_level level, std::string_view message) override;
  std::int64_t now_ns() override;
  aura_status emit_evidence(const std::string& instance, nlohmann::json patch) override;
  std::string read_world() override;
  std::string read_task() override;
  aura_status model_chat(const std::string& instance, std::string_view request_json,
                         std::string& response) override;
  void run_finished(const std::string& instance, std::uint64_t run, std::int32_t state,
                    std::string_view message) override;

  std::string read_run() override;

  void set_world(std::string world_json);
  // What read_run serves (default: no_run_json()).
  void set_run(std::string run_json);

  // Snapshots of what was received so far, in arrival order.
  std::vector<Evidence> evidence() const;
  std::vector<RunReport> run_reports() const;
  // Log lines "instance: message" received at `level` or above, in arrival order.
  std::vector<std::string> log_lines(aura_log_level level = AURA_LOG_TRACE) const;

 private:
  struct LogLine {
    aura_log_level level;
    std::string text;
  };
  mutable std::mutex mutex_;
  std::string world_json_;
  std::string task_json_;
  std::string run_json_;
  std::vector<Evidence> evidence_;
  std::vector<RunReport> run_reports_;
  std::vector<LogLine> log_lines_;
};

// The ABI status a model call's outcome is answered with (host->model_chat):
// invalid_request -> AURA_INVALID_ARGUMENT, not_configured -> AURA_NOT_SUPPORTED,
// replay_miss -> AURA_NOT_FOUND, cancelled -> AURA_STOPPED, failed -> AURA_ERROR.
aura_status to_aura_status(model::ChatStatus status);

}  // namespace aura::plugin
