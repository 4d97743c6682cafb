#include "aura/plugin/host_services.hpp"

#include <chrono>

#include <spdlog/spdlog.h>

namespace aura::plugin {
namespace {

spdlog::level::level_enum to_spdlog(aura_log_level level) {
  switch (level) {
    case AURA_LOG_TRACE:
      return spdlog::level::trace;
    case AURA_LOG_DEBUG:
      return spdlog::level::debug;
    case AURA_LOG_INFO:
      return spdlog::level::info;
    case AURA_LOG_WARN:
      return spdlog::level::warn;
    default:
      return spdlog::level::err;
  }
}

}  // namespace

nlohmann::json no_run_json(const std::string& task_dir) {
  return {{"task_dir", task_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(task_dir)},
          {"output_dir", nullptr},
          {"clock", nullptr},
          {"source", nullptr}};
}

std::string HostServices::read_run() { return no_run_json().dump(); }

DefaultHostServices::DefaultHostServices(std::string world_json, std::string task_json)
    : world_json_(std::move(world_json)), task_json_(std::move(task_json)), run_json_(no_run_json().dump()) {}

void DefaultHostServices::log(const std::string& instance, aura_log_level level, std::string_view message) {
  spdlog::log(to_spdlog(level), "[{}] {}", instance, message);
  std::lock_guard lock(mutex_);
  log_lines_.push_back({level, instance + ": " + std::string(message)});
}

std::int64_t DefaultHostServices::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

aura_status DefaultHostServices::emit_evidence(const std::string& instance, nlohmann::json patch) {
  const std::int64_t t = now_ns();
  std::lock_guard lock(mutex_);
  evidence_.push_back({instance, std::move(patch), t});
  return AURA_OK;
}

std::string DefaultHostServices::read_world() {
  std::lock_guard lock(mutex_);
  return world_json_;
}

std::string DefaultHostServices::read_task() {
  std::lock_guard lock(mutex_);
  return task_json_;
}

aura_status DefaultHostServices::model_chat(const std::string& /*instance*/, std::string_view /*request_json*/,
                                            std::string& /*response*/) {
  return AURA_NOT_SUPPORTED;  // no model client in this host
}

void DefaultHostServices::run_finished(const std::string& instance, std::uint64_t run, std::int32_t state,
                                       std::string_view message) {
  std::lock_guard lock(mutex_);
  run_reports_.push_back({instance, run, state, std::string(message)});
}

std::string DefaultHostServices::read_run() {
  std::lock_guard lock(mutex_);
  return run_json_;
}

void DefaultHostServices::set_run(std::string run_json) {
  std::lock_guard lock(mutex_);
  run_json_ = std::move(run_json);
}

void DefaultHostServices::set_world(std::string world_json) {
  std::lock_guard lock(mutex_);
  world_json_ = std::move(world_json);
}

std::vector<Evidence> DefaultHostServices::evidence() const {
  std::lock_guard lock(mutex_);
  return evidence_;
}

std::vector<RunReport> DefaultHostServices::run_reports() const {
  std::lock_guard lock(mutex_);
  return run_reports_;
}

std::vector<std::string> DefaultHostServices::log_lines(aura_log_level level) const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& l : log_lines_) {
    if (l.level >= level) out.push_back(l.text);
  }
  return out;
}

aura_status to_aura_status(model::ChatStatus status) {
  switch (status) {
    case model::ChatStatus::ok: return AURA_OK;
    case model::ChatStatus::invalid_request: return AURA_INVALID_ARGUMENT;
    case model::ChatStatus::not_configured: return AURA_NOT_SUPPORTED;
    case model::ChatStatus::replay_miss: return AURA_NOT_FOUND;
    case model::ChatStatus::cancelled: return AURA_STOPPED;
    case model::ChatStatus::failed: return AURA_ERROR;
  }
  return AURA_ERROR;
}

}  // namespace aura::plugin
